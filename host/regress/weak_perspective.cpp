#include "host/regress/weak_perspective.hpp"

namespace vkm::host::regress {

Points camera_to_crop(const Points& p, const Eigen::Vector3f& cam, CameraModel model) {
  const float s = cam[0], tx = cam[1], ty = cam[2];
  Points b(p.rows(), 3);
  for (Eigen::Index i = 0; i < p.rows(); ++i) {
    if (model == CameraModel::body) {
      b(i, 0) = (p(i, 0) * s + tx) * 112.f;
      b(i, 1) = (p(i, 1) * s + ty) * 112.f;
    } else {
      b(i, 0) = (p(i, 0) + tx) * s * 112.f;
      b(i, 1) = (p(i, 1) + ty) * s * 112.f;
    }
    b(i, 2) = p(i, 2) * s * 112.f;
  }
  return b;
}

Points crop_to_image(const Points& b, double ratio, Eigen::Vector2d top_left) {
  const float r = float(ratio);  // the division uses the ratio in float32, as numpy does
  const Eigen::Vector2d offset = top_left + Eigen::Vector2d::Constant(112.0 / ratio);  // float64
  Points o(b.rows(), 3);
  for (Eigen::Index i = 0; i < b.rows(); ++i) {
    for (int c = 0; c < 3; ++c) o(i, c) = b(i, c) / r;
    for (int c = 0; c < 2; ++c) o(i, c) = float(double(o(i, c)) + offset[c]);
  }
  return o;
}

Eigen::Vector3d body_camera_in_image(const Eigen::Vector3f& c, double ratio, Eigen::Vector2d tl) {
  const double unit = 112.0 / ratio;
  return {unit * c[0], tl.x() + unit * (1 + c[1]), tl.y() + unit * (1 + c[2])};
}

Eigen::Vector3f body_camera_from_image(const Eigen::Vector3d& i, double ratio, Eigen::Vector2d tl) {
  const double unit = 112.0 / ratio;
  return {float(i[0] / unit), float((i[1] - tl.x()) / unit - 1), float((i[2] - tl.y()) / unit - 1)};
}

}  // namespace vkm::host::regress
