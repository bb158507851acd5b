#pragma once
// What the regression modules say about one person, before integration: the
// body module's SMPL rotations, shape and crop camera, and each hand module's
// global rotation and finger pose (left hands already un-mirrored).
#include <Eigen/Dense>

#include <array>
#include <optional>

namespace vkm::host {

struct HandEstimate {
  Eigen::Vector3f global_orient;  // hand module's global rotation (axis-angle), un-mirrored for left hands
  Eigen::Matrix<float, 45, 1> fingers;
};

struct BodyEstimate {
  std::array<Eigen::Matrix3f, 24> rotmat;  // SMPL's 24 local rotations (0 = global)
  Eigen::Matrix<float, 10, 1> betas;
  Eigen::Vector3f camera;  // weak perspective (s, tx, ty) in crop terms
};

struct Estimates {
  BodyEstimate body;
  std::optional<HandEstimate> right, left;
};

}  // namespace vkm::host
