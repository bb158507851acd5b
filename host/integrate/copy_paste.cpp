#include "host/integrate/copy_paste.hpp"

#include "models/rotations.hpp"

namespace vkm::host::integrate {
namespace {

// SMPL joint indices of the chains from the root to each elbow.
constexpr std::array<int, 7> kRightChain = {0, 3, 6, 9, 14, 17, 19};
constexpr std::array<int, 7> kLeftChain = {0, 3, 6, 9, 13, 16, 18};
constexpr int kRightWrist = 21, kLeftWrist = 20;

Eigen::Matrix3f chain_rotation(const std::array<Eigen::Matrix3f, 24>& R, const std::array<int, 7>& chain) {
  Eigen::Matrix3f M = Eigen::Matrix3f::Identity();
  for (int j : chain) M = M * R[j];  // root first
  return M;
}

}  // namespace

BodyParams copy_paste(const Estimates& in) {
  std::array<Eigen::Matrix3f, 24> R = in.body.rotmat;
  BodyParams out;
  out.right_hand_pose.setZero();
  out.left_hand_pose.setZero();
  // Right first, then left (the left chain does not pass through the right wrist).
  if (in.right) {
    const Eigen::Matrix3f parent = chain_rotation(R, kRightChain);
    R[kRightWrist] = parent.transpose() * models::axis_angle_to_matrix(in.right->global_orient);
    out.right_hand_pose = in.right->fingers;
  }
  if (in.left) {
    const Eigen::Matrix3f parent = chain_rotation(R, kLeftChain);
    R[kLeftWrist] = parent.transpose() * models::axis_angle_to_matrix(in.left->global_orient);
    out.left_hand_pose = in.left->fingers;
  }
  for (int j = 0; j < 24; ++j) out.body_pose_72.segment<3>(3 * j) = models::matrix_to_axis_angle(R[j]);
  out.global_orient = out.body_pose_72.head<3>();
  out.body_pose = out.body_pose_72.segment<63>(3);
  out.betas = in.body.betas;
  out.right_wrist_local = R[kRightWrist];
  out.left_wrist_local = R[kLeftWrist];
  return out;
}

}  // namespace vkm::host::integrate
