#pragma once
// BVH motion capture file of an animated body: the 55-joint skeleton's rest
// offsets (metres, export frame: animated_body.hpp) and one line of channels
// per frame. The root has Xposition Yposition Zposition and every joint
// Zrotation Xrotation Yrotation (R = Rz Rx Ry, degrees), the order most
// readers expect. BVH needs evenly spaced frames: the file runs from the
// track's first frame to its last at 1/fps, and frames the person was not
// seen in are interpolated (slerp for rotations, linear for the root).
#include <Eigen/Dense>

#include <string>

#include "host/animation/animated_body.hpp"

namespace vkm::host::animation {

// Angles (z, x, y) in radians with R = Rz(z) Rx(x) Ry(y); of the two
// solutions, and their turns by 2 pi, the one closest to `previous`, so that
// consecutive frames do not jump by a turn.
Eigen::Vector3d euler_zxy(const Eigen::Matrix3d& R, const Eigen::Vector3d& previous = Eigen::Vector3d::Zero());

void write_bvh(const std::string& path, const AnimatedBody& body);

}  // namespace vkm::host::animation
