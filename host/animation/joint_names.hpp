#pragma once
// The names of SMPL-X's 55 joints in the model's order, as the `smplx`
// package and the SMPL-X Blender add-on name their bones (the eyes are
// `left_eye_smplhf` / `right_eye_smplhf` there too). Exports name their bones
// by this table, so a rig made for the official add-on finds them.
#include <array>
#include <string_view>

#include "smplx/model.hpp"

namespace vkm::host::animation {

extern const std::array<std::string_view, smplx::kJoints> kJointNames;

}  // namespace vkm::host::animation
