#include "host/fit/arm_fitter.hpp"

#include <ceres/ceres.h>

#include "host/fit/costs.hpp"
#include "host/fit/rig.hpp"

namespace vkm::host::fit {
namespace {

struct Flat {
  std::array<double, 3> global{}, jaw{};
  std::array<double, 63> body{};
  std::array<double, 45> left{}, right{};
  std::array<double, kBetas> betas{};
};

Flat flat(const BodyParams& c) {
  Flat x;
  for (int i = 0; i < 3; ++i) x.global[i] = c.global_orient[i], x.jaw[i] = c.jaw_pose[i];
  for (int i = 0; i < 63; ++i) x.body[i] = c.body_pose[i];
  for (int i = 0; i < 45; ++i) x.left[i] = c.left_hand_pose[i], x.right[i] = c.right_hand_pose[i];
  for (int i = 0; i < kBetas; ++i) x.betas[i] = c.betas[i];
  return x;
}

Posed<double> posed(const Rig& rig, const Flat& x) {
  return pose_rig(rig, x.global.data(), x.body.data(), x.left.data(), x.right.data(), x.jaw.data(), x.betas.data());
}

int side_index(smplx::Side side) { return side == smplx::Side::left ? 0 : 1; }

}  // namespace

ArmFitter::ArmFitter(const smplx::Model& model) : rig_(std::make_unique<Rig>(model)) {}
ArmFitter::~ArmFitter() = default;

Eigen::Matrix<double, 21, 2> ArmFitter::hand_points(const BodyParams& params, const Camera& camera,
                                                     smplx::Side side) const {
  const Flat x = flat(params);
  const Posed<double> p = posed(*rig_, x);
  Eigen::Matrix<double, 21, 2> out;
  const int first = ArmKeypointCost::first_point(side_index(side));
  for (int i = 0; i < 21; ++i) {
    const Vec3 X = point(*rig_, p, first + i, x.betas.data());
    out.row(i) = Eigen::RowVector2d(camera[0] * X.x() + camera[1], camera[0] * X.y() + camera[2]);
  }
  return out;
}

Eigen::Vector2d ArmFitter::wrist(const BodyParams& params, const Camera& camera, smplx::Side side) const {
  return hand_points(params, camera, side).row(0).transpose();  // OpenPose hand point 0 is the wrist joint
}

double ArmFitter::arm_length(const BodyParams& params, smplx::Side side) const {
  const Flat x = flat(params);
  const Posed<double> p = posed(*rig_, x);
  const int s = side_index(side);
  const int shoulder = ArmKeypointCost::shoulder(s), elbow = ArmKeypointCost::elbow(s), wrist = elbow + 2;
  return (p.rest[shoulder] - p.rest[elbow]).norm() + (p.rest[elbow] - p.rest[wrist]).norm();
}

BodyParams ArmFitter::fit(const BodyParams& start, const Camera& camera, smplx::Side side, const Eigen::Vector2d& shift,
                          int iterations) const {
  const int s = side_index(side);
  const Flat x = flat(start);
  const Eigen::Matrix<double, 21, 2> now = hand_points(start, camera, side);
  auto* cost = new ArmKeypointCost{*rig_, s, x.global, x.jaw, {camera[0], camera[1], camera[2]}, x.body, x.left,
                                   x.right, x.betas, {}};
  for (int i = 0; i < 21; ++i) cost->target[i] = now.row(i).transpose() + shift;
  const int shoulder = ArmKeypointCost::shoulder(s), elbow = ArmKeypointCost::elbow(s);
  std::array<double, 3> sh, el;
  for (int c = 0; c < 3; ++c) sh[c] = x.body[(shoulder - 1) * 3 + c], el[c] = x.body[(elbow - 1) * 3 + c];
  ceres::Problem problem;
  problem.AddResidualBlock(ArmKeypointCost::Create(cost), nullptr, sh.data(), el.data());
  // A weak pull toward the starting arm (per radian, against image units of
  // the hand's 21 points): it settles the twist the 2D points cannot see.
  const double pull = 0.01 * camera[0] * camera[0];
  problem.AddResidualBlock(DeviationCost<3>::Create(Eigen::Map<const Eigen::Vector3d>(sh.data()), pull), nullptr, sh.data());
  problem.AddResidualBlock(DeviationCost<3>::Create(Eigen::Map<const Eigen::Vector3d>(el.data()), pull), nullptr, el.data());
  ceres::Solver::Summary summary;
  ceres::Solve(small_problem_options(iterations), &problem, &summary);
  BodyParams out = start;
  for (int c = 0; c < 3; ++c)
    out.body_pose[(shoulder - 1) * 3 + c] = float(sh[c]), out.body_pose[(elbow - 1) * 3 + c] = float(el[c]);
  out.body_pose_72.segment<63>(3) = out.body_pose;
  return out;
}

}  // namespace vkm::host::fit
