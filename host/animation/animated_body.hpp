#pragma once
// A tracked person as an animation tool wants them: one shaped SMPL-X mesh in
// its rest pose, skinned to the 55-joint skeleton, and per frame a local
// rotation for every joint plus the root's position.
//
// The export frame is metres, y up, the camera at the origin looking down -z
// (glTF's convention; BVH's usual one): a point p of the camera frame (x right,
// y down, z forward, where joints_3d + transl lives) is E p with
// E = diag(1, -1, -1), a half turn about x. The rest pose is SMPL-X's own
// (y up, facing +z); the root carries E times the global orientation, and
// sits at E (J_pelvis + transl). Posed with these rotations the skeleton's
// joints are exactly E (joints + transl) of vkmocap's forward pass for the
// track's shape; the skinned mesh differs from SMPL-X's only by the pose
// correctives, which linear blend skinning in a game engine does not have.
#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <array>
#include <vector>

#include "host/animation/track_motion.hpp"
#include "smplx/model.hpp"

namespace vkm::host::animation {

// Half a turn about x: the camera frame (y down, z forward) to the export frame (y up).
Eigen::Matrix3d camera_to_export();

struct RestBody {
  std::array<int, smplx::kJoints> parents{};
  Eigen::Matrix<double, smplx::kJoints, 3> joints;   // rest joint positions (model frame = export frame at rest)
  Eigen::MatrixXf vertices;                          // V x 3, the shaped rest mesh
  Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor> faces;
  // Up to `kInfluences` (joint, weight) pairs per vertex, weights summing to 1.
  static constexpr int kInfluences = 8;
  Eigen::Matrix<int, Eigen::Dynamic, kInfluences, Eigen::RowMajor> skin_joints;
  Eigen::Matrix<float, Eigen::Dynamic, kInfluences, Eigen::RowMajor> skin_weights;
  int influences = 4;                                // 4 or 8: the most any vertex needs
  std::vector<Eigen::MatrixXf> expression_offsets;   // per expression coefficient: V x 3 per unit
};

struct PoseKey {
  int frame = 0;
  std::array<Eigen::Quaterniond, smplx::kJoints> local;  // rotation of each joint relative to its parent
  Eigen::Vector3d root_position;                         // the pelvis, export frame
  Eigen::VectorXd expression;                            // coefficients of RestBody::expression_offsets
};

struct AnimatedBody {
  int person_id = -1;
  double fps = 0;
  RestBody rest;
  std::vector<PoseKey> keys;  // frame order
  bool animates_expression = false;  // some frame has a non-zero expression
};

// The track's rest body (its mean shape: the pipeline gives a track one shape)
// and poses. Throws when the track's joints do not come out of `model` with
// the track's own parameters (a tracks file made with another body model).
AnimatedBody animate_track(const smplx::Model& model, const TrackMotion& track, double fps);

// World (export-frame) joint positions of a key, by forward kinematics.
Eigen::Matrix<double, smplx::kJoints, 3> posed_joints(const RestBody& rest, const PoseKey& key);

}  // namespace vkm::host::animation
