#include "host/smooth/motion_vector.hpp"

#include <cmath>

#include "host/regress/weak_perspective.hpp"

namespace vkm::host::smooth {
namespace {

template <class P, class F>
void for_each_rotation(P& p, F f) {
  f(0, p.global_orient.data());
  for (int j = 0; j < 21; ++j) f(1 + j, p.body_pose.data() + 3 * j);
  for (int j = 0; j < 15; ++j) f(22 + j, p.left_hand_pose.data() + 3 * j);
  for (int j = 0; j < 15; ++j) f(37 + j, p.right_hand_pose.data() + 3 * j);
  f(52, p.jaw_pose.data());
  f(53, p.leye_pose.data());
  f(54, p.reye_pose.data());
}

Eigen::Vector4d quaternion_of(const float* aa) {
  const Eigen::Vector3d v(aa[0], aa[1], aa[2]);
  const double angle = v.norm();
  const Eigen::Quaterniond q =
      angle < 1e-12 ? Eigen::Quaterniond::Identity() : Eigen::Quaterniond(Eigen::AngleAxisd(angle, v / angle));
  return {q.w(), q.x(), q.y(), q.z()};
}

void axis_angle_of(Eigen::Vector4d q, float* aa) {
  q.normalize();
  if (q[0] < 0) q = -q;  // angle in [0, pi]
  const Eigen::Vector3d xyz = q.tail<3>();
  const double s = xyz.norm();
  const Eigen::Vector3d v = s < 1e-12 ? Eigen::Vector3d(2 * xyz) : Eigen::Vector3d(xyz / s * (2 * std::atan2(s, q[0])));
  for (int i = 0; i < 3; ++i) aa[i] = float(v[i]);
}

Eigen::Vector2d top_left(const PersonResult& p) { return {p.body_crop.top_left.x, p.body_crop.top_left.y}; }

}  // namespace

Eigen::VectorXd rotation_quaternions(const BodyParams& p, const Eigen::VectorXd* align_to) {
  Eigen::VectorXd q(4 * kRotations);
  for_each_rotation(p, [&](int r, const float* aa) {
    Eigen::Vector4d v = quaternion_of(aa);
    if (align_to && v.dot(align_to->segment<4>(4 * r)) < 0) v = -v;
    q.segment<4>(4 * r) = v;
  });
  return q;
}

void set_rotations(BodyParams& p, const Eigen::VectorXd& q) {
  for_each_rotation(p, [&](int r, float* aa) { axis_angle_of(q.segment<4>(4 * r), aa); });
  p.body_pose_72.head<3>() = p.global_orient;
  p.body_pose_72.segment<63>(3) = p.body_pose;
}

double image_scale(const PersonResult& person) {
  return regress::body_camera_in_image(person.body_camera, person.body_crop.scale_ratio, top_left(person))[0];
}

std::optional<Eigen::Vector3d> camera_coordinates(const PersonResult& person, double scale_ref) {
  const Eigen::Vector3d S_T = regress::body_camera_in_image(person.body_camera, person.body_crop.scale_ratio, top_left(person));
  if (!(S_T[0] > 0) || !(scale_ref > 0)) return std::nullopt;
  return Eigen::Vector3d(std::log(S_T[0]), S_T[1] / scale_ref, S_T[2] / scale_ref);
}

void set_camera(PersonResult& person, const Eigen::Vector3d& c, double scale_ref) {
  const Eigen::Vector3d image_camera(std::exp(c[0]), c[1] * scale_ref, c[2] * scale_ref);
  person.body_camera = regress::body_camera_from_image(image_camera, person.body_crop.scale_ratio, top_left(person));
}

}  // namespace vkm::host::smooth
