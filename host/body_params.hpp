#pragma once
// The one SMPL-X parameter set every stage after regression passes on, under
// the `smplx` package's names (hand poses are 45-d, relative to the mean hand:
// use_pca=False, flat_hand_mean=False).
#include <Eigen/Dense>

namespace vkm::host {

struct BodyParams {
  Eigen::Matrix<float, 72, 1> body_pose_72;  // SMPL's 24 rotations as axis-angle (0 = global), wrists as integrated
  Eigen::Vector3f global_orient;              // SMPL-X global_orient
  Eigen::Matrix<float, 63, 1> body_pose;      // SMPL-X body_pose: joints 1..21
  Eigen::Matrix<float, 45, 1> right_hand_pose, left_hand_pose;  // zeros for a missing hand (SMPL-X's mean)
  Eigen::Matrix<float, 10, 1> betas;
  Eigen::Vector3f jaw_pose = Eigen::Vector3f::Zero();  // copy-paste leaves the jaw closed; the optimiser fits it
  Eigen::Matrix<float, 10, 1> expression = Eigen::Matrix<float, 10, 1>::Zero();
  Eigen::Matrix3f right_wrist_local, left_wrist_local;  // the wrists' local rotations (copy-paste's Eq. 8)
};

// Every axis-angle of `p` as the same rotation with its angle in [0, pi]
// (integration can leave angles of many turns; readers expect the short form).
void wrap_axis_angle(float* axis_angle);
void wrap_axis_angles(BodyParams& p);

}  // namespace vkm::host
