#pragma once
// Copy-paste integration (the paper's Eq. 8): the body module's rotations,
// with each wrist's local rotation replaced by the one that puts the hand at
// the hand module's global rotation through the body's kinematic chain:
//   R_local = (R_0 R_3 R_6 R_9 R_collar R_shoulder R_elbow)^T R_hand.
// Finger poses come from the hand modules; betas from the body module.
#include "host/body_params.hpp"
#include "host/estimates.hpp"

namespace vkm::host::integrate {

BodyParams copy_paste(const Estimates& estimates);

}  // namespace vkm::host::integrate
