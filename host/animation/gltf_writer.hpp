#pragma once
// glTF 2.0 binary (.glb) of an animated body: the shaped SMPL-X mesh skinned
// to the 55-joint skeleton (bones named as SMPL-X's joints), one animation of
// every joint's rotation and the root's translation at the frames' times
// (frame index / fps, so the files of one video line up), and the expression
// blend shapes as morph targets with their weights animated where the face
// stage gave expressions. Export frame: animated_body.hpp.
#include <string>

#include "host/animation/animated_body.hpp"

namespace vkm::host::animation {

// Writes `path` whole or not at all (a partial file renamed when complete).
void write_glb(const std::string& path, const AnimatedBody& body);

}  // namespace vkm::host::animation
