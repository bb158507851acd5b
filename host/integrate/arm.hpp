#pragma once
// One arm of a body as the wrist integration network sees it (the paper's
// Appendix A2): the shoulder's global orientation (so the network need not
// know the rest of the body) and the elbow's local rotation, both
// axis-angle. The chain to the shoulder is pelvis, spine1-3, collar (SMPL-X
// joints 0, 3, 6, 9, 13/14); the wrist is joint 20 (left) / 21 (right).
//
// Left arms go through the right arm's network mirrored: reflecting the
// scene in the body's sagittal plane (x -> -x in the body and the camera
// frames) maps a rotation R to M R M, M = diag(-1, 1, 1), i.e. an axis-angle
// (x, y, z) to (x, -y, -z), swaps left and right, and negates image x.
#include <Eigen/Dense>

#include "host/body_params.hpp"
#include "smplx/parts.hpp"

namespace vkm::host::integrate {

struct ArmPose {
  Eigen::Vector3f shoulder_global = Eigen::Vector3f::Zero();  // axis-angle, in the camera-aligned model frame
  Eigen::Vector3f elbow_local = Eigen::Vector3f::Zero();
};

struct ArmJoints {
  int collar, shoulder, elbow, wrist;
};
ArmJoints arm_joints(smplx::Side side);

// Local rotation of SMPL-X joint j (0 = global orientation, 1..21 body pose).
Eigen::Matrix3f local_rotation(const BodyParams& params, int joint);
// Global rotation of the collar, the shoulder's parent (product of the chain, root first).
Eigen::Matrix3f collar_global(const BodyParams& params, smplx::Side side);
// The hand's global rotation through the body's chain (what copy-paste set it to).
Eigen::Matrix3f hand_global(const BodyParams& params, smplx::Side side);

ArmPose arm_of(const BodyParams& params, smplx::Side side);
// The body with that arm's shoulder and elbow set to `arm`, and the wrist's
// local rotation recomputed so that the hand keeps the global rotation
// `hand` (copy-paste's Gamma). Nothing else changes.
BodyParams with_arm(const BodyParams& params, smplx::Side side, const ArmPose& arm, const Eigen::Matrix3f& hand);

Eigen::Vector3f mirror_axis_angle(const Eigen::Vector3f& r);
ArmPose mirror(const ArmPose& arm);

}  // namespace vkm::host::integrate
