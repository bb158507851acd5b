#include "host/regress/world_translation.hpp"

#include <cmath>
#include <limits>
#include <numbers>

namespace vkm::host::regress {

PinholeCamera pinhole_camera(int width, int height, double focal_px) {
  constexpr double kDefaultFieldOfView = 60.0 * std::numbers::pi / 180.0;
  PinholeCamera c;
  c.focal_px = focal_px > 0 ? focal_px : 0.5 * width / std::tan(0.5 * kDefaultFieldOfView);
  c.principal = {0.5 * width, 0.5 * height};
  return c;
}

Eigen::Vector3d world_translation(double S, const Eigen::Vector2d& T, double anchor_z, const PinholeCamera& camera) {
  if (!(S > 0)) return Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  const Eigen::Vector2d xy = (T - camera.principal) / S;
  return {xy.x(), xy.y(), camera.focal_px / S - anchor_z};
}

}  // namespace vkm::host::regress
