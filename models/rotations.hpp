#pragma once
// Rotation conversions of the regression heads, exactly as the reference
// code computes them (see ../shared/golden/frankmocap/README.md).
#include <Eigen/Dense>

namespace vkm::models {

// 6 values read as a 3x2 row-major matrix: columns a1 = (v0, v2, v4), a2 = (v1, v3, v5);
// Gram-Schmidt (normalising by max(|v|, 1e-12)) and b3 = b1 x b2.
Eigen::Matrix3f rot6d_to_matrix(const float* v);

// The torchgeometry quaternion route (eps 1e-6) used by BodyMocap.
Eigen::Vector3f matrix_to_axis_angle(const Eigen::Matrix3f& R);

// FrankMocap's Rodrigues: theta^2 > 1e-6 divides by (theta + 1e-6), else I + [r]x.
Eigen::Matrix3f axis_angle_to_matrix(const Eigen::Vector3f& r);

}  // namespace vkm::models
