#include "host/body_params.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace vkm::host {

void wrap_axis_angle(float* aa) {
  Eigen::Map<Eigen::Vector3f> v(aa);
  const double angle = v.cast<double>().norm();
  if (angle <= std::numbers::pi) return;
  // The same rotation with its angle in [0, pi]: angle - 2 pi k about the
  // axis, negated to a positive angle about the opposite axis when needed.
  const Eigen::Vector3d axis = v.cast<double>() / angle;
  double wrapped = std::remainder(angle, 2 * std::numbers::pi);  // in [-pi, pi]
  v = (axis * wrapped).cast<float>();
}

float* smplx_parameter(BodyParams& p, int i) {
  switch (i) {
    case 0: return p.global_orient.data();
    case 1: return p.body_pose.data();
    case 2: return p.left_hand_pose.data();
    case 3: return p.right_hand_pose.data();
    case 4: return p.jaw_pose.data();
    case 5: return p.betas.data();
    case 6: return p.expression.data();
    case 7: return p.leye_pose.data();
    case 8: return p.reye_pose.data();
  }
  throw std::out_of_range("smplx_parameter: no parameter " + std::to_string(i));
}

void wrap_axis_angles(BodyParams& p) {
  wrap_axis_angle(p.global_orient.data());
  for (int j = 0; j < 21; ++j) wrap_axis_angle(p.body_pose.data() + 3 * j);
  for (int j = 0; j < 15; ++j) wrap_axis_angle(p.left_hand_pose.data() + 3 * j);
  for (int j = 0; j < 15; ++j) wrap_axis_angle(p.right_hand_pose.data() + 3 * j);
  wrap_axis_angle(p.jaw_pose.data());
  wrap_axis_angle(p.leye_pose.data());
  wrap_axis_angle(p.reye_pose.data());
  for (int j = 0; j < 24; ++j) wrap_axis_angle(p.body_pose_72.data() + 3 * j);
}

}  // namespace vkm::host
