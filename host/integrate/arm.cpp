#include "host/integrate/arm.hpp"

#include "models/rotations.hpp"
#include "smplx/model.hpp"

namespace vkm::host::integrate {

ArmJoints arm_joints(smplx::Side side) {
  if (side == smplx::Side::left) return {smplx::kLeftCollar, smplx::kLeftShoulder, smplx::kLeftElbow, smplx::kLeftWrist};
  return {smplx::kRightCollar, smplx::kRightShoulder, smplx::kRightElbow, smplx::kRightWrist};
}

Eigen::Matrix3f local_rotation(const BodyParams& p, int joint) {
  const Eigen::Vector3f r = joint == 0 ? p.global_orient : Eigen::Vector3f(p.body_pose.segment<3>(3 * (joint - 1)));
  return models::axis_angle_to_matrix(r);
}

Eigen::Matrix3f collar_global(const BodyParams& p, smplx::Side side) {
  Eigen::Matrix3f R = Eigen::Matrix3f::Identity();
  for (int j : {int(smplx::kPelvis), int(smplx::kSpine1), int(smplx::kSpine2), int(smplx::kSpine3), arm_joints(side).collar})
    R = R * local_rotation(p, j);
  return R;
}

Eigen::Matrix3f hand_global(const BodyParams& p, smplx::Side side) {
  const ArmJoints a = arm_joints(side);
  return collar_global(p, side) * local_rotation(p, a.shoulder) * local_rotation(p, a.elbow) * local_rotation(p, a.wrist);
}

ArmPose arm_of(const BodyParams& p, smplx::Side side) {
  const ArmJoints a = arm_joints(side);
  ArmPose arm;
  arm.shoulder_global = models::matrix_to_axis_angle(collar_global(p, side) * local_rotation(p, a.shoulder));
  arm.elbow_local = p.body_pose.segment<3>(3 * (a.elbow - 1));
  return arm;
}

BodyParams with_arm(const BodyParams& p, smplx::Side side, const ArmPose& arm, const Eigen::Matrix3f& hand) {
  const ArmJoints a = arm_joints(side);
  BodyParams out = p;
  const Eigen::Matrix3f collar = collar_global(p, side);
  const Eigen::Matrix3f shoulder_global = models::axis_angle_to_matrix(arm.shoulder_global);
  const Eigen::Matrix3f elbow = models::axis_angle_to_matrix(arm.elbow_local);
  const Eigen::Matrix3f wrist = (shoulder_global * elbow).transpose() * hand;
  out.body_pose.segment<3>(3 * (a.shoulder - 1)) = models::matrix_to_axis_angle(collar.transpose() * shoulder_global);
  out.body_pose.segment<3>(3 * (a.elbow - 1)) = arm.elbow_local;
  out.body_pose.segment<3>(3 * (a.wrist - 1)) = models::matrix_to_axis_angle(wrist);
  out.body_pose_72.segment<63>(3) = out.body_pose;
  (side == smplx::Side::left ? out.left_wrist_local : out.right_wrist_local) = wrist;
  return out;
}

Eigen::Vector3f mirror_axis_angle(const Eigen::Vector3f& r) { return {r.x(), -r.y(), -r.z()}; }

ArmPose mirror(const ArmPose& arm) { return {mirror_axis_angle(arm.shoulder_global), mirror_axis_angle(arm.elbow_local)}; }

}  // namespace vkm::host::integrate
