#include "host/face/eye_fitter.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <chrono>
#include <cmath>

#include "host/fit/costs.hpp"

namespace vkm::host::face {
namespace {

constexpr double kDefaultEyeballRadius = 0.012;  // m: a human eyeball's

// The eyeball's radius: the mean distance of the vertices skinned (almost)
// wholly to the eye joints from those joints, at the mean shape.
double model_eyeball_radius(const smplx::Model& model, const fit::Rig& rig) {
  double sum = 0;
  int n = 0;
  for (int eye : {smplx::kLeftEye, smplx::kRightEye}) {
    const Eigen::Vector3d joint = rig.joints0.segment<3>(3 * eye);
    for (int v = 0; v < model.num_vertices; ++v)
      if (model.weights.coeff(v, eye) > 0.9) {
        sum += (model.v_template.row(v).transpose().cast<double>() - joint).norm();
        ++n;
      }
  }
  return n >= 10 ? sum / n : kDefaultEyeballRadius;
}

// The head's world rotation: the eyes' parent (both eyes share it).
Eigen::Matrix3d head_rotation(const fit::Rig& rig, const BodyParams& b) {
  std::array<double, 3> global, jaw;
  std::array<double, 63> body;
  std::array<double, fit::kBetas> betas{};
  const std::array<double, 45> flat{};
  for (int i = 0; i < 3; ++i) global[i] = b.global_orient[i], jaw[i] = b.jaw_pose[i];
  for (int i = 0; i < 63; ++i) body[i] = b.body_pose[i];
  std::array<bool, smplx::kJoints> need{};
  for (int j = smplx::kHead; j >= 0; j = rig.parents[std::size_t(j)]) need[std::size_t(j)] = true;
  const fit::Posed<double> posed = fit::pose_rig(rig, global.data(), body.data(), flat.data(), flat.data(), jaw.data(),
                                                 betas.data(), need);
  return posed.R[std::size_t(rig.parents[smplx::kLeftEye])];
}

// o(e) / s: the iris against the corners' middle, in the head's frame turned
// to the image's, for an eye turned by (about x, about y).
template <class T>
void iris_offset(const Eigen::Matrix3d& head, double radius, double scale, const T* turn, T* offset) {
  const T aa[3] = {turn[0], turn[1], T(0)};
  const T forward[3] = {T(0), T(0), T(radius)};
  T iris[3];
  ceres::AngleAxisRotatePoint(aa, forward, iris);   // r R(e) f, from the ball's centre
  iris[2] -= T(radius - EyeFitter::kIrisAhead);     // the centre is a - r along f
  for (int r = 0; r < 2; ++r) {
    T x = T(0);
    for (int c = 0; c < 3; ++c) x += T(head(r, c)) * iris[c];
    offset[r] = T(scale) * x;
  }
}

// One eye's iris offset against the observed one, in units of sigma.
struct IrisCost {
  Eigen::Matrix3d head;
  double radius, scale;  // the eyeball's (m); the camera's pixels per metre
  Eigen::Vector2d observed;
  double inv_sigma;

  static ceres::CostFunction* Create(const Eigen::Matrix3d& head, double radius, double scale,
                                     const Eigen::Vector2d& observed, double sigma) {
    return new ceres::AutoDiffCostFunction<IrisCost, 2, 2>(new IrisCost{head, radius, scale, observed, 1 / sigma});
  }
  template <class T>
  bool operator()(const T* turn, T* residual) const {
    T offset[2];
    iris_offset(head, radius, scale, turn, offset);
    for (int r = 0; r < 2; ++r) residual[r] = (offset[r] - T(observed[r])) * T(inv_sigma);
    return true;
  }
};

}  // namespace

const char* to_string(EyeStatus s) {
  switch (s) {
    case EyeStatus::fitted: return "fitted";
    case EyeStatus::no_iris: return "no iris points: eyes at rest";
    case EyeStatus::no_eye_corners: return "no face-mesh eye corners: eyes at rest";
    case EyeStatus::face_not_fitted: return "face not fitted: eyes at rest";
  }
  return "?";
}

EyeFitter::EyeFitter(const smplx::Model& model, EyeFitOptions options)
    : rig_(model), radius_(model_eyeball_radius(model, rig_)), options_(options) {}

std::array<Eigen::Vector2d, 2> EyeFitter::iris_offsets(const BodyParams& body, const fit::Camera& camera) const {
  const Eigen::Matrix3d head = head_rotation(rig_, body);
  std::array<Eigen::Vector2d, 2> out;
  for (int k = 0; k < 2; ++k) {
    const Eigen::Vector3f& pose = k == 0 ? body.reye_pose : body.leye_pose;
    const double turn[2] = {pose[0], pose[1]};
    iris_offset(head, radius_, camera[0], turn, out[std::size_t(k)].data());
  }
  return out;
}

EyeFit EyeFitter::fit(const BodyParams& body, const fit::Camera& camera, const std::vector<Keypoint>& iris,
                      const std::vector<Keypoint>& mesh) const {
  const auto start = std::chrono::steady_clock::now();
  EyeFit result;
  if (iris.size() != kIrisKeypoints) return result;
  if (mesh.size() != kFaceMeshKeypoints) {
    result.status = EyeStatus::no_eye_corners;
    return result;
  }
  const Eigen::Matrix3d head = head_rotation(rig_, body);
  constexpr int kCorners[2][2] = {{33, 133}, {362, 263}};  // the right eye's, the left eye's (face-mesh indices)
  std::array<std::array<double, 2>, 2> turn{};
  std::array<Eigen::Vector2d, 2> observed;
  std::array<bool, 2> used{};
  ceres::Problem problem;
  for (int k = 0; k < 2; ++k) {
    const Keypoint* p = &iris[std::size_t(5 * k)];
    const Keypoint &a = mesh[std::size_t(kCorners[k][0])], &b = mesh[std::size_t(kCorners[k][1])];
    bool usable = a.confidence > options_.confidence && b.confidence > options_.confidence;
    for (int i = 0; i < 5; ++i) usable &= p[i].confidence > options_.confidence && std::isfinite(p[i].x) && std::isfinite(p[i].y);
    if (!usable || !std::isfinite(a.x + a.y + b.x + b.y)) continue;
    observed[std::size_t(k)] = Eigen::Vector2d(p[0].x - 0.5 * (a.x + b.x), p[0].y - 0.5 * (a.y + b.y));
    // The iris's edge points span its diameter.
    const double diameter = 0.5 * (std::hypot(p[1].x - p[3].x, p[1].y - p[3].y) + std::hypot(p[2].x - p[4].x, p[2].y - p[4].y));
    const double sigma = std::max(0.5, 0.2 * diameter);
    problem.AddResidualBlock(IrisCost::Create(head, radius_, camera[0], observed[std::size_t(k)], sigma), nullptr,
                             turn[std::size_t(k)].data());
    problem.AddResidualBlock(
        fit::DeviationCost<2>::Create(Eigen::Vector2d::Zero(), 1 / (options_.eye_sigma * options_.eye_sigma)), nullptr,
        turn[std::size_t(k)].data());
    // A steep penalty on turns beyond the limit (both components).
    const double lo[2] = {-options_.max_angle, -options_.max_angle}, hi[2] = {options_.max_angle, options_.max_angle};
    problem.AddResidualBlock(fit::SoftLimitCost<2>::Create(lo, hi, 1e4), nullptr, turn[std::size_t(k)].data());
    used[std::size_t(k)] = true;
  }
  if (!used[0] && !used[1]) return result;
  ceres::Solver::Summary summary;
  ceres::Solve(fit::small_problem_options(options_.max_iterations), &problem, &summary);
  result.status = EyeStatus::fitted;
  result.right = Eigen::Vector3f(float(turn[0][0]), float(turn[0][1]), 0.f);
  result.left = Eigen::Vector3f(float(turn[1][0]), float(turn[1][1]), 0.f);
  BodyParams fitted = body;
  fitted.reye_pose = result.right, fitted.leye_pose = result.left;
  const std::array<Eigen::Vector2d, 2> offsets = iris_offsets(fitted, camera);
  double total = 0;
  int n = 0;
  for (int k = 0; k < 2; ++k)
    if (used[std::size_t(k)]) total += (offsets[std::size_t(k)] - observed[std::size_t(k)]).norm(), ++n;
  result.error_px = total / n;
  result.milliseconds = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace vkm::host::face
