#pragma once
// What the smoothers filter, as vectors: the rotations of a person's SMPL-X
// parameters as unit quaternions, and the camera in coordinates where its
// translation does not carry the scale's noise.
#include <Eigen/Dense>

#include "host/frame_result.hpp"

namespace vkm::host::smooth {

// Global orient, body (21), left hand (15), right hand (15), jaw, left and right eye.
constexpr int kRotations = 1 + 21 + 15 + 15 + 1 + 2;

// 4 * kRotations values (w, x, y, z per rotation); with `align_to`, each
// quaternion is taken on the side of the one there (q and -q are the same
// rotation; an average or filter must not mix the two).
Eigen::VectorXd rotation_quaternions(const BodyParams& p, const Eigen::VectorXd* align_to = nullptr);
// Writes them back as axis-angles of angle <= pi (renormalising each);
// body_pose_72 follows global_orient and body_pose.
void set_rotations(BodyParams& p, const Eigen::VectorXd& quaternions);

// The body camera as image_xy = S p_xy + T, in the smoothers' coordinates
// (log S, Tx / S0, Ty / S0), S0 a scale fixed per track: dividing T by each
// frame's noisy S would put the scale's noise into the translation. Nothing
// for a non-positive scale.
std::optional<Eigen::Vector3d> camera_coordinates(const PersonResult& person, double scale_ref);
void set_camera(PersonResult& person, const Eigen::Vector3d& coordinates, double scale_ref);
double image_scale(const PersonResult& person);

}  // namespace vkm::host::smooth
