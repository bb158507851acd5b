#include "models/rotations.hpp"

#include <cmath>

namespace vkm::models {

Eigen::Matrix3f rot6d_to_matrix(const float* v) {
  Eigen::Vector3f a1(v[0], v[2], v[4]), a2(v[1], v[3], v[5]);
  Eigen::Vector3f b1 = a1 / std::max(a1.norm(), 1e-12f);
  Eigen::Vector3f u = a2 - b1.dot(a2) * b1;
  Eigen::Vector3f b2 = u / std::max(u.norm(), 1e-12f);
  Eigen::Matrix3f R;
  R.col(0) = b1, R.col(1) = b2, R.col(2) = b1.cross(b2);
  return R;
}

Eigen::Vector3f matrix_to_axis_angle(const Eigen::Matrix3f& R) {
  const float eps = 1e-6f;
  Eigen::Vector4f q;  // (w, x, y, z) before normalisation
  float t;
  if (R(2, 2) < eps) {
    if (R(0, 0) > R(1, 1)) {
      t = 1 + R(0, 0) - R(1, 1) - R(2, 2);
      q << R(2, 1) - R(1, 2), t, R(1, 0) + R(0, 1), R(0, 2) + R(2, 0);
    } else {
      t = 1 - R(0, 0) + R(1, 1) - R(2, 2);
      q << R(0, 2) - R(2, 0), R(1, 0) + R(0, 1), t, R(2, 1) + R(1, 2);
    }
  } else {
    if (R(0, 0) < -R(1, 1)) {
      t = 1 - R(0, 0) - R(1, 1) + R(2, 2);
      q << R(1, 0) - R(0, 1), R(0, 2) + R(2, 0), R(2, 1) + R(1, 2), t;
    } else {
      t = 1 + R(0, 0) + R(1, 1) + R(2, 2);
      q << t, R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1);
    }
  }
  q *= 0.5f / std::sqrt(t);
  const float w = q[0];
  const Eigen::Vector3f xyz = q.tail<3>();
  const float s = xyz.norm();
  if (s == 0) return xyz * 2;
  const float angle = w >= 0 ? 2 * std::atan2(s, w) : 2 * std::atan2(-s, -w);
  return xyz * (angle / s);
}

Eigen::Matrix3f axis_angle_to_matrix(const Eigen::Vector3f& r) {
  const float theta2 = r.squaredNorm();
  Eigen::Matrix3f R;
  if (theta2 > 1e-6f) {
    const float theta = std::sqrt(theta2);
    const Eigen::Vector3f w = r / (theta + 1e-6f);  // not quite unit, as upstream
    const float c = std::cos(theta), s = std::sin(theta), k = 1 - c;
    R << c + w.x() * w.x() * k, w.x() * w.y() * k - w.z() * s, w.y() * s + w.x() * w.z() * k,
        w.z() * s + w.x() * w.y() * k, c + w.y() * w.y() * k, -w.x() * s + w.y() * w.z() * k,
        -w.y() * s + w.x() * w.z() * k, w.x() * s + w.y() * w.z() * k, c + w.z() * w.z() * k;
    return R;
  }
  R << 1, -r.z(), r.y(), r.z(), 1, -r.x(), -r.y(), r.x(), 1;
  return R;
}

}  // namespace vkm::models
