#pragma once
// Where the hand module puts the wrist in the image: the target of the wrist
// integration network when no detector saw the wrist (FrankMocap bbox JSON,
// or a low-confidence keypoint).
//
// The hand module poses a right hand only (left hands are mirrored in): its
// SMPL-X call has the body at rest with global_orient 0, the right wrist's
// local rotation R = the predicted hand rotation and the hand module's own
// betas, and it shifts every point so that the right index1 joint (40) is the
// origin before the hand camera projects it (translation first: b_xy = 112 s
// (p_xy + t), README of ../shared/golden/frankmocap, section 5). Every parent
// of the wrist is at rest, so the wrist's shifted position is closed-form:
//   p = J21 - (J21 + R (J40 - J21)) = -R (J40 - J21)
// with J the model's rest joints for those betas (fingers do not move joints
// 21 and 40). Left hands: computed in the mirrored space the network saw,
// then mirrored back about the crop's centre.
#include <Eigen/Dense>

#include "host/estimates.hpp"
#include "smplx/model.hpp"

namespace vkm::host::regress {

// Image pixels (x right, y down). `left`: the estimate is of a left hand
// (HandEstimate holds it un-mirrored).
Eigen::Vector2d hand_wrist_in_image(const smplx::Model& model, const HandEstimate& hand, bool left);

}  // namespace vkm::host::regress
