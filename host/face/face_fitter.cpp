#include "host/face/face_fitter.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "host/face/face_costs.hpp"
#include "host/fit/costs.hpp"
#include "smplx/forward.hpp"

namespace vkm::host::face {
namespace {

// Every joint's local rotation as the forward pass poses it (the hands relative to their mean, eyes at rest).
std::array<Eigen::Matrix3d, smplx::kJoints> local_rotations(const fit::Rig& rig, const BodyParams& b) {
  std::array<Eigen::Matrix3d, smplx::kJoints> R;
  for (Eigen::Matrix3d& r : R) r.setIdentity();
  auto rot = [](const Eigen::Vector3d& aa) { return smplx::rodrigues<double>(aa); };
  R[0] = rot(b.global_orient.cast<double>());
  for (int j = 1; j <= smplx::kBodyJoints; ++j) R[j] = rot(b.body_pose.segment<3>(3 * (j - 1)).cast<double>());
  R[smplx::kJaw] = rot(b.jaw_pose.cast<double>());
  for (int k = 0; k < smplx::kHandJoints; ++k) {
    R[smplx::kLeftHandFirst + k] = rot(b.left_hand_pose.segment<3>(3 * k).cast<double>() + rig.hand_mean_left.segment<3>(3 * k));
    R[smplx::kRightHandFirst + k] = rot(b.right_hand_pose.segment<3>(3 * k).cast<double>() + rig.hand_mean_right.segment<3>(3 * k));
  }
  return R;
}

struct Pose {
  std::array<double, 3> global{}, head{}, jaw{};
  std::array<double, 63> body{};
  std::array<double, fit::kBetas> betas{};
  std::array<double, fit::kExpressions> expression{};
};

Pose pose_of(const BodyParams& b) {
  Pose p;
  for (int i = 0; i < 3; ++i) p.global[i] = b.global_orient[i], p.jaw[i] = b.jaw_pose[i];
  for (int i = 0; i < 63; ++i) p.body[i] = b.body_pose[i];
  for (int i = 0; i < fit::kBetas; ++i) p.betas[i] = b.betas[i];
  for (int i = 0; i < fit::kExpressions; ++i) p.expression[i] = b.expression[i];
  for (int i = 0; i < 3; ++i) p.head[i] = p.body[(smplx::kHead - 1) * 3 + i];
  return p;
}

}  // namespace

void apply_face(BodyParams& body, const FaceFit& fit) {
  body.body_pose.segment<3>(3 * (smplx::kHead - 1)) = fit.head_local;
  body.body_pose_72.segment<3>(3 * smplx::kHead) = fit.head_local;
  body.jaw_pose = fit.jaw;
  body.expression = fit.expression;
}

const char* reason(FaceStatus s) {
  switch (s) {
    case FaceStatus::fitted: return "";
    case FaceStatus::too_few_points: return "too few face points";
    case FaceStatus::no_face_points: return "no face points";
  }
  return "?";
}

const char* to_string(FaceStatus s) {
  switch (s) {
    case FaceStatus::fitted: return "fitted";
    case FaceStatus::too_few_points: return "too few face points: kept the face integration gave";
    case FaceStatus::no_face_points: return "no face points: kept the face integration gave";
  }
  return "?";
}

FaceFitter::FaceFitter(const smplx::Model& model, FaceFitOptions options, const formats::CanonicalFaceMesh* mesh)
    : points_(model), options_(options) {
  if (mesh) points_.add_face_mesh(register_face_mesh(model, *mesh));
}

Eigen::Matrix<double, Eigen::Dynamic, 2> FaceFitter::project_landmarks(const BodyParams& body, const fit::Camera& camera,
                                                                       const std::vector<const FaceLandmark*>& landmarks) const {
  const Pose p = pose_of(body);
  const auto local = local_rotations(points_.rig(), body);
  const std::vector<Eigen::Vector3d> offsets = points_.corrective_offsets(local);
  const std::array<double, 45> flat{};  // the hands do not move the face
  const fit::Posed<double> posed = fit::pose_rig(points_.rig(), p.global.data(), p.body.data(), flat.data(), flat.data(),
                                                 p.jaw.data(), p.betas.data(), fit::all_joints(), p.expression.data());
  std::array<double, kFreeFeatures> features;
  free_features(p.head.data(), p.jaw.data(), features.data());
  Eigen::Matrix<double, Eigen::Dynamic, 2> out(Eigen::Index(landmarks.size()), 2);
  for (std::size_t k = 0; k < landmarks.size(); ++k) {
    if (!landmarks[k]) {
      out.row(Eigen::Index(k)).setConstant(std::nan(""));
      continue;
    }
    const fit::V3<double> X = posed_landmark(points_, posed, *landmarks[k], p.betas.data(), p.expression.data(), offsets, features.data());
    out.row(Eigen::Index(k)) << camera[0] * X[0] + camera[1], camera[0] * X[1] + camera[2];
  }
  return out;
}

Eigen::Matrix<double, kFacePoints, 2> FaceFitter::project(const BodyParams& body, const fit::Camera& camera) const {
  const int row = FacePoints::contour_row_for(local_rotations(points_.rig(), body));
  std::vector<const FaceLandmark*> landmarks;
  for (int k = 0; k < kFacePoints; ++k) landmarks.push_back(points_.landmark(k, row));
  return project_landmarks(body, camera, landmarks);
}

Eigen::Matrix<double, Eigen::Dynamic, 2> FaceFitter::project_mesh(const BodyParams& body, const fit::Camera& camera) const {
  if (!points_.has_mesh()) throw std::logic_error("the face fitter was built without the face mesh");
  std::vector<const FaceLandmark*> landmarks;
  for (int i = 0; i < points_.mesh_points(); ++i) landmarks.push_back(&points_.mesh_landmark(i));
  return project_landmarks(body, camera, landmarks);
}

FaceFit FaceFitter::fit(const BodyParams& body, const fit::Camera& camera, const std::vector<Keypoint>& face,
                        const std::vector<Keypoint>& mesh, const FaceStart* from) const {
  const auto started = std::chrono::steady_clock::now();
  FaceFit result;
  result.head_local = body.body_pose.segment<3>(3 * (smplx::kHead - 1));
  result.jaw = body.jaw_pose;
  result.expression = body.expression;
  result.camera = camera;
  const auto local = local_rotations(points_.rig(), body);
  const int row = FacePoints::contour_row_for(local);
  // The usable points (the mesh's where it is given and registered, else
  // OpenPose's 68) and their extent: the noise scale follows the face's size in the image.
  const bool use_mesh = points_.has_mesh() && int(mesh.size()) == points_.mesh_points();
  const std::vector<Keypoint>& observed = use_mesh ? mesh : face;
  const int candidates = use_mesh ? points_.mesh_points() : kFacePoints;
  std::vector<int> used;
  std::vector<const FaceLandmark*> landmarks;
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e30), hi = Eigen::Vector2d::Constant(-1e30);
  for (int k = 0; k < candidates && k < int(observed.size()); ++k) {
    const Keypoint& q = observed[std::size_t(k)];
    const FaceLandmark* l = use_mesh ? &points_.mesh_landmark(k) : points_.landmark(k, row);
    if (!(q.confidence > options_.confidence) || !std::isfinite(q.x) || !std::isfinite(q.y) || !l) continue;
    used.push_back(k);
    landmarks.push_back(l);
    lo = lo.cwiseMin(Eigen::Vector2d(q.x, q.y)), hi = hi.cwiseMax(Eigen::Vector2d(q.x, q.y));
  }
  result.points = int(used.size());
  result.mesh = use_mesh;
  if (used.empty()) return result;
  const double share = double(candidates) / kFacePoints;
  if (double(used.size()) < options_.min_points * share) {
    result.status = FaceStatus::too_few_points;
    return result;
  }
  const double sigma = std::max(1.0, 0.015 * (hi - lo).maxCoeff());
  std::vector<FacePointCost::Point> targets;
  for (std::size_t i = 0; i < used.size(); ++i) {
    const Keypoint& q = observed[std::size_t(used[i])];
    targets.push_back({landmarks[i], Eigen::Vector2d(q.x, q.y), q.confidence / (sigma * sigma) / share});
  }

  Pose x = pose_of(body);
  // The jaw's limits (fit::kJawLow/kJawHigh, below); integration's jaw is brought inside them first.
  for (int i = 0; i < 3; ++i) x.jaw[i] = std::clamp(x.jaw[i], fit::kJawLow[i], fit::kJawHigh[i]);
  const std::array<double, 3> head0 = x.head, jaw0 = x.jaw;
  if (from) {
    for (int i = 0; i < 3; ++i) x.jaw[i] = std::clamp(double(from->jaw[i]), fit::kJawLow[i], fit::kJawHigh[i]);
    for (int i = 0; i < fit::kExpressions; ++i) x.expression[i] = from->expression[i];
  }
  // The body's camera, kept (a constant of the cost): the face is read where
  // the body put it, so the result is consistent with the body's mesh and keypoints.
  const std::array<double, 3> cam = {camera[0], camera[1], camera[2]};
  ceres::Problem problem;
  problem.AddResidualBlock(
      FacePointCost::Create(points_, targets, points_.corrective_offsets(local), x.global.data(), x.body.data(), x.betas.data(),
                            cam.data(), 3.0 * sigma),
      nullptr, x.head.data(), x.jaw.data(), x.expression.data());
  using V3 = Eigen::Vector3d;
  using VE = Eigen::Matrix<double, fit::kExpressions, 1>;
  const double h = 1 / (options_.head_sigma * options_.head_sigma);
  problem.AddResidualBlock(fit::DeviationCost<3>::Create(Eigen::Map<const V3>(head0.data()), h), nullptr, x.head.data());
  const double jo = 1 / (options_.jaw_open_sigma * options_.jaw_open_sigma), js = 1 / (options_.jaw_side_sigma * options_.jaw_side_sigma);
  problem.AddResidualBlock(fit::DeviationCost<3>::Create(Eigen::Map<const V3>(jaw0.data()), V3(jo, js, js)), nullptr,
                           x.jaw.data());
  problem.AddResidualBlock(
      fit::DeviationCost<fit::kExpressions>::Create(VE::Zero(), 1 / (options_.expression_sigma * options_.expression_sigma)),
      nullptr, x.expression.data());
  // The jaw's limits, softly (hard bounds took up to 40 iterations where the
  // jaw wants to be at one: Ceres projects its steps onto them).
  problem.AddResidualBlock(fit::SoftLimitCost<3>::Create(fit::kJawLow, fit::kJawHigh, options_.jaw_limit_weight),
                           nullptr, x.jaw.data());
  ceres::Solver::Summary summary;
  ceres::Solve(fit::small_problem_options(options_.max_iterations), &problem, &summary);

  result.status = FaceStatus::fitted;
  result.iterations = int(summary.iterations.size());
  if (std::getenv("VKMOCAP_FIT_REPORT"))  // as the body fitter's
    std::fprintf(stderr, "face fit: %zu iterations, %.1f ms, %s\n", summary.iterations.size(), summary.total_time_in_seconds * 1e3,
                 ceres::TerminationTypeToString(summary.termination_type));
  for (int i = 0; i < 3; ++i) result.head_local[i] = float(x.head[i]), result.jaw[i] = float(x.jaw[i]);
  for (int i = 0; i < fit::kExpressions; ++i) result.expression[i] = float(x.expression[i]);
  result.camera = fit::Camera(cam[0], cam[1], cam[2]);
  BodyParams fitted = body;
  apply_face(fitted, result);
  const Eigen::Matrix<double, Eigen::Dynamic, 2> projected = project_landmarks(fitted, result.camera, landmarks);
  double total = 0;
  for (std::size_t i = 0; i < used.size(); ++i) {
    const Keypoint& q = observed[std::size_t(used[i])];
    total += (projected.row(Eigen::Index(i)) - Eigen::RowVector2d(q.x, q.y)).norm();
  }
  result.error_px = total / double(used.size());
  result.milliseconds = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
  return result;
}

}  // namespace vkm::host::face
