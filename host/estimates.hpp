#pragma once
// What the regression modules say about one person, before integration: the
// body module's SMPL rotations, shape and crop camera, and each hand module's
// global rotation, finger pose, shape and crop camera (left hands already
// un-mirrored), with the crop's geometry to map the camera back to the image.
#include <Eigen/Dense>

#include <array>
#include <optional>

namespace vkm::host {

struct HandEstimate {
  Eigen::Vector3f global_orient;  // hand module's global rotation (axis-angle), un-mirrored for left hands
  Eigen::Matrix<float, 45, 1> fingers;
  Eigen::Matrix<float, 10, 1> betas = Eigen::Matrix<float, 10, 1>::Zero();  // the hand module's own shape
  Eigen::Vector3f camera = Eigen::Vector3f::Zero();  // weak perspective (s, tx, ty) in crop terms; left: tx un-mirrored
  double crop_scale_ratio = 0;                       // HandCrop::scale_ratio (crop pixels per image pixel)
  Eigen::Vector2d crop_top_left = Eigen::Vector2d::Zero();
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
