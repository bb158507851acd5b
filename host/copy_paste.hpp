#pragma once
// Copy-paste integration (the paper's Eq. 8): the body module's rotations,
// with each wrist's local rotation replaced by the one that puts the hand at
// the hand module's global rotation through the body's kinematic chain:
//   R_local = (R_0 R_3 R_6 R_9 R_collar R_shoulder R_elbow)^T R_hand.
// Finger poses come from the hand modules; betas from the body module.
#include <Eigen/Dense>

#include <array>
#include <optional>

namespace vkm::host {

struct HandEstimate {
  Eigen::Vector3f global_orient;  // hand module's global rotation (axis-angle), un-mirrored for left hands
  Eigen::Matrix<float, 45, 1> fingers;
};

struct CopyPasteInput {
  std::array<Eigen::Matrix3f, 24> body_rotmat;  // body module: SMPL's 24 local rotations (0 = global)
  Eigen::Matrix<float, 10, 1> betas;
  std::optional<HandEstimate> right, left;
};

struct CopyPasteResult {
  Eigen::Matrix<float, 72, 1> body_pose_72;  // all 24 rotations as axis-angle, wrists replaced
  Eigen::Vector3f global_orient;              // SMPL-X global_orient
  Eigen::Matrix<float, 63, 1> body_pose;      // SMPL-X body_pose: joints 1..21
  Eigen::Matrix<float, 45, 1> right_hand_pose, left_hand_pose;  // zeros for a missing hand (SMPL-X's mean)
  Eigen::Matrix<float, 10, 1> betas;
  Eigen::Vector3f jaw_pose = Eigen::Vector3f::Zero();  // copy-paste leaves the jaw closed; the optimiser fits it
  Eigen::Matrix3f right_wrist_local, left_wrist_local;
};

CopyPasteResult copy_paste(const CopyPasteInput& input);

}  // namespace vkm::host
