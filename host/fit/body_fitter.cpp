#include "host/fit/body_fitter.hpp"

#include <ceres/ceres.h>

#include <array>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>

#include "host/fit/costs.hpp"
#include "host/fit/rig.hpp"

namespace vkm::host::fit {
namespace {

struct Parameters {
  std::array<double, 3> global{}, jaw{}, camera{};
  std::array<double, 63> body{};
  std::array<double, 45> left{}, right{};
  std::array<double, kBetas> betas{};
  std::array<double, kExpressions> expression{};
};

Parameters parameters_of(const BodyParams& c) {
  Parameters x;
  for (int i = 0; i < 3; ++i) x.global[i] = c.global_orient[i];
  for (int i = 0; i < 63; ++i) x.body[i] = c.body_pose[i];
  for (int i = 0; i < 45; ++i) x.left[i] = c.left_hand_pose[i], x.right[i] = c.right_hand_pose[i];
  for (int i = 0; i < kBetas; ++i) x.betas[i] = c.betas[i];
  for (int i = 0; i < 3; ++i) x.jaw[i] = c.jaw_pose[i];
  for (int i = 0; i < kExpressions; ++i) x.expression[i] = c.expression[i];
  return x;
}

// Where a fit without a regressed pose starts: upright and facing the camera,
// in the mean pose (arms stretched out sideways) or with the arms down.
enum class ColdStart { mean_pose, arms_down };
constexpr double kArmsDownRad = 1.1;  // the shoulders' turn about z that lowers the arms toward the sides

Parameters cold_start(ColdStart cold) {
  Parameters x;
  x.global = {M_PI, 0, 0};  // upright, facing the camera: model y up is image y down
  if (cold == ColdStart::arms_down) {
    // Body joint j's axis-angle is body[(j - 1) * 3 ...]; z turns the arm in the frontal plane.
    x.body[(smplx::kLeftShoulder - 1) * 3 + 2] = -kArmsDownRad;
    x.body[(smplx::kRightShoulder - 1) * 3 + 2] = kArmsDownRad;
  }
  return x;
}

Posed<double> pose_of(const Rig& rig, const Parameters& x) {
  return pose_rig(rig, x.global.data(), x.body.data(), x.left.data(), x.right.data(), x.jaw.data(), x.betas.data(),
                  all_joints(), x.expression.data());
}

BodyParams to_result(const Parameters& x) {
  BodyParams c{};
  for (int i = 0; i < 3; ++i) c.global_orient[i] = float(x.global[i]);
  for (int i = 0; i < 63; ++i) c.body_pose[i] = float(x.body[i]);
  for (int i = 0; i < 45; ++i) c.left_hand_pose[i] = float(x.left[i]), c.right_hand_pose[i] = float(x.right[i]);
  for (int i = 0; i < kBetas; ++i) c.betas[i] = float(x.betas[i]);
  for (int i = 0; i < 3; ++i) c.jaw_pose[i] = float(x.jaw[i]);
  for (int i = 0; i < kExpressions; ++i) c.expression[i] = float(x.expression[i]);
  c.body_pose_72.setZero();
  c.body_pose_72.head(3) = c.global_orient;
  c.body_pose_72.segment(3, 63) = c.body_pose;
  c.right_wrist_local = c.left_wrist_local = Eigen::Matrix3f::Identity();
  return c;
}

Eigen::Matrix<double, Eigen::Dynamic, 3> model_points(const Rig& rig, const Parameters& x) {
  const Posed<double> p = pose_of(rig, x);
  Eigen::Matrix<double, Eigen::Dynamic, 3> out(kPoints, 3);
  for (int k = 0; k < kPoints; ++k) out.row(k) = point(rig, p, k, x.betas.data(), x.expression.data()).transpose();
  return out;
}

// image = s * (x, y) + t
Eigen::Matrix<double, Eigen::Dynamic, 2> project_points(const Rig& rig, const Parameters& x,
                                                         const std::array<double, 3>& camera) {
  const Eigen::Matrix<double, Eigen::Dynamic, 2> xy = model_points(rig, x).leftCols(2);
  return (camera[0] * xy).rowwise() + Eigen::RowVector2d(camera[1], camera[2]);
}

double mean_error(const Rig& rig, const Parameters& x, const std::vector<Keypoint>& kp) {
  const auto proj = project_points(rig, x, x.camera);
  double total = 0;
  int n = 0;
  for (int k = 0; k < kPoints; ++k) {
    const Keypoint& t = kp[openpose_index(k)];
    if (t.confidence <= 0.3f) continue;
    total += std::hypot(proj(k, 0) - t.x, proj(k, 1) - t.y);
    ++n;
  }
  return n ? total / n : 0;
}

// Scale and translation that put the model's torso (neck, mid-hip, shoulders, hips) on the detected one.
std::array<double, 3> torso_camera(const Rig& rig, const Parameters& x, const std::vector<Keypoint>& kp) {
  const auto model = project_points(rig, x, {1, 0, 0});
  std::vector<int> torso;
  for (int k : {1, 8, 2, 5, 9, 12})
    if (kp[std::size_t(k)].confidence > 0.3f) torso.push_back(k);
  if (torso.size() < 2) {  // any two points will do
    torso.clear();
    for (int k = 0; k < 25; ++k)
      if (kp[std::size_t(k)].confidence > 0.3f) torso.push_back(k);
  }
  if (torso.size() < 2) return {1, 0, 0};
  Eigen::Vector2d mc(0, 0), ic(0, 0);
  for (int k : torso) mc += model.row(k).transpose(), ic += Eigen::Vector2d(kp[std::size_t(k)].x, kp[std::size_t(k)].y);
  mc /= double(torso.size()), ic /= double(torso.size());
  double num = 0, den = 0;
  for (int k : torso) {
    const Eigen::Vector2d m = model.row(k).transpose() - mc, i = Eigen::Vector2d(kp[std::size_t(k)].x, kp[std::size_t(k)].y) - ic;
    num += m.norm() * i.norm(), den += m.squaredNorm();
  }
  const double s = den > 0 ? num / den : 1;
  return {s, ic.x() - s * mc.x(), ic.y() - s * mc.y()};
}

// Whether the fit has F_world: the detector gave the 25 body points in 3D.
bool has_world_points(const FitInput& in, const FitWeights& w) { return in.world.size() >= 25 && w.world > 0; }

// How well x explains the detections: the sum of squared residuals (twice
// Ceres' cost) of the robust body-keypoint and 3D-point terms, without the
// priors (which pull toward the start), so that fits of one input from
// different starts compare.
double data_cost(const Rig& rig, const Parameters& x, const FitInput& in, const std::vector<Keypoint>& kp,
                 const FitWeights& w) {
  auto sum_of_squares = [](ceres::CostFunction* f, std::vector<const double*> blocks) {
    const std::unique_ptr<ceres::CostFunction> cost(f);
    std::vector<double> r(std::size_t(cost->num_residuals()));
    if (!cost->Evaluate(blocks.data(), r.data(), nullptr)) return std::numeric_limits<double>::infinity();
    double sum = 0;
    for (double v : r) sum += v * v;
    return sum;
  };
  // In pixels, as the last stages count it.
  double total = sum_of_squares(KeypointCost<25>::Create(rig, 0, -1, kp, w, 1.0),
                                {x.global.data(), x.body.data(), x.jaw.data(), x.betas.data(), x.camera.data()});
  if (has_world_points(in, w))
    total += sum_of_squares(WorldCost::Create(rig, in.world, kp, w), {x.global.data(), x.body.data(), x.jaw.data(), x.betas.data()});
  return total;
}

// The recipe: which terms each stage adds, what it holds fixed, how long it runs.
struct Stage {
  bool only_without_regression;  // stage 0: a start for a body no regression placed
  bool body_keypoints_only;      // F_2d on BODY_25 alone (else every group with a keypoint)
  bool priors_and_world;         // F_pri and, where the detector gives 3D points, F_world
  bool hold_hands;               // the hand poses held fixed
  bool camera_and_global_only;   // everything but camera and global orientation held fixed
  bool stay_near_previous;       // F_3d: the body joints stay near the previous stage's
  bool hand_meshes;              // F_mesh for each hand the hand module saw (regression only)
  bool coarse_2d;                // with 3D points, F_2d counted as on a person of at most FitWeights::coarse_px_per_m
  int (*iterations)(const FitOptions&);
  bool ends_stage1;              // its error is FitResult::stage1_error_px
};

// Stage 0 (no regression to start from): camera and global orientation on the
// body keypoints alone. Stage 1: F_2d + F_pri [+ F_world]; the body first
// (1a, hands held), then everything (1b), so that the hands' keypoints do not
// twist an arm that is not in place yet. Stage 2: + F_mesh (hands the hand
// module saw) + F_3d.
//
// Where the detector gave 3D body points, stage 0 and stage 1's first half
// (1a) count the 2D error of a large person coarsely. F_2d is in pixels and
// F_world and the priors are not, so the larger the person in the image, the
// more the 2D term outweighs the 3D points that tell a limb's depth, and a
// limb that starts far off settled folded or the wrong way round (the 3D
// points' robust term hardly pulls at several times its scale). Counted as
// on a person of FitWeights::coarse_px_per_m, the 2D term weighs as it does
// there against F_world and the priors in stage 1a, and its robust scale
// (40 px there) spans as much of the body in stage 0; the later stages, in
// pixels, then fit the keypoints as closely as before. (Without 3D points the
// limbs' depth is a guess either way, and fits from 2D keypoints alone came
// out neither better nor worse on the whole: bench/README.md.)
constexpr Stage kStages[] = {
    {.only_without_regression = true, .body_keypoints_only = true, .camera_and_global_only = true, .coarse_2d = true,
     .iterations = [](const FitOptions&) { return 10; }},
    {.body_keypoints_only = true, .priors_and_world = true, .hold_hands = true, .coarse_2d = true,
     .iterations = [](const FitOptions& o) { return o.stage1_iterations / 2; }},
    {.priors_and_world = true,
     .iterations = [](const FitOptions& o) { return o.stage1_iterations - o.stage1_iterations / 2; },
     .ends_stage1 = true},
    {.priors_and_world = true, .stay_near_previous = true, .hand_meshes = true,
     .iterations = [](const FitOptions& o) { return o.stage2_iterations; }},
};

}  // namespace

int BodyFitter::keypoint_index(int k) { return openpose_index(k); }

BodyFitter::BodyFitter(const smplx::Model& m) : rig_(std::make_unique<Rig>(m)) {}

BodyFitter::~BodyFitter() = default;

Eigen::Matrix<double, Eigen::Dynamic, 2> BodyFitter::project(const BodyParams& c, const Eigen::Vector3d& camera) const {
  return project_points(*rig_, parameters_of(c), {camera[0], camera[1], camera[2]});
}

Eigen::Matrix<double, Eigen::Dynamic, 3> BodyFitter::points_3d(const BodyParams& c) const {
  return model_points(*rig_, parameters_of(c));
}

namespace {

// One fit from `x`; the time budget counts from `start`.
FitResult fit_from(const Rig& rig, const FitInput& in, const FitOptions& o, Parameters x,
                   std::chrono::steady_clock::time_point start) {
  const FitWeights& w = o.weights;
  std::vector<Keypoint> kp = in.keypoints;
  kp.resize(kOpenPoseKeypoints);
  const Parameters x0 = x;
  if (in.camera) x.camera = {(*in.camera)[0], (*in.camera)[1], (*in.camera)[2]};
  else x.camera = torso_camera(rig, x, kp);

  FitResult result;
  result.initial_error_px = mean_error(rig, x, kp);

  // Keypoint groups: body 0..24, left hand 25..45, right hand 46..66, face 67..117 (model points).
  struct Group {
    int first, count, side;
  };
  const Group groups[4] = {{0, 25, -1}, {25, 21, 0}, {46, 21, 1}, {67, 51, -1}};
  // The coarse stages' unit of 2D error (Stage::coarse_2d): a pixel of a
  // person no larger than w.coarse_px_per_m, where the fit has 3D points.
  const double coarse_unit_px =
      has_world_points(in, w) && w.coarse_px_per_m > 0 ? std::max(1.0, x.camera[0] / w.coarse_px_per_m) : 1.0;
  auto add_keypoints = [&](ceres::Problem& problem, bool body_only, double unit_px) {
    for (const Group& g : groups) {
      if (body_only && &g != &groups[0]) continue;
      // A group with no detected keypoint adds nothing but work.
      bool any = false;
      for (int i = 0; i < g.count; ++i) any |= kp[std::size_t(openpose_index(g.first + i))].confidence > 0.05f;
      if (!any) continue;
      // The expression is a parameter of the face term only: the body, world
      // and 3D-joint terms pose a neutral face (its effect on the head's
      // joints and the nose, eye and ear vertices is millimetres), while the
      // result and its errors are the expressed model.
      if (g.count == 51) {  // the face, with the expression free
        problem.AddResidualBlock(FaceKeypointCost::Create(rig, g.first, kp, w, unit_px), nullptr, x.global.data(), x.body.data(),
                                 x.jaw.data(), x.betas.data(), x.camera.data(), x.expression.data());
        continue;
      }
      double* third = g.side == 0 ? x.left.data() : g.side == 1 ? x.right.data() : x.jaw.data();
      ceres::CostFunction* cost = g.count == 25 ? KeypointCost<25>::Create(rig, g.first, g.side, kp, w, unit_px)
                                                : KeypointCost<21>::Create(rig, g.first, g.side, kp, w, unit_px);
      problem.AddResidualBlock(cost, nullptr, x.global.data(), x.body.data(), third, x.betas.data(), x.camera.data());
    }
  };
  auto add_priors_and_world = [&](ceres::Problem& problem) {
    problem.AddResidualBlock(DeviationCost<kBetas>::Create(Eigen::Matrix<double, kBetas, 1>::Zero(), w.shape), nullptr,
                             x.betas.data());
    problem.AddResidualBlock(
        DeviationCost<63>::Create(Eigen::Map<const Eigen::Matrix<double, 63, 1>>(x0.body.data()),
                                  body_pose_weights(in.warm_start ? w.warm_pose : w.pose)),
        nullptr, x.body.data());
    for (auto [hand, hand0] : {std::pair{x.left.data(), x0.left.data()}, std::pair{x.right.data(), x0.right.data()}})
      problem.AddResidualBlock(DeviationCost<45>::Create(Eigen::Map<const Eigen::Matrix<double, 45, 1>>(hand0), w.hand_pose),
                               nullptr, hand);
    problem.AddResidualBlock(DeviationCost<3>::Create(Eigen::Vector3d::Zero(), w.pose), nullptr, x.jaw.data());
    problem.AddResidualBlock(SoftLimitCost<3>::Create(kJawLow, kJawHigh, w.bend_limit), nullptr, x.jaw.data());
    if (problem.HasParameterBlock(x.expression.data()))
      problem.AddResidualBlock(DeviationCost<kExpressions>::Create(Eigen::Matrix<double, kExpressions, 1>::Zero(), w.expression),
                               nullptr, x.expression.data());
    problem.AddResidualBlock(HingeCost::Create(w.bend_limit, w.hinge), nullptr, x.body.data());
    if (has_world_points(in, w))
      problem.AddResidualBlock(WorldCost::Create(rig, in.world, kp, w), nullptr, x.global.data(), x.body.data(),
                               x.jaw.data(), x.betas.data());
  };
  auto add_stay_near_previous = [&](ceres::Problem& problem) {
    const Posed<double> previous = pose_of(rig, x);
    std::array<Vec3, Joints3dCost::kCount> target;
    for (int j = 0; j < Joints3dCost::kCount; ++j) target[j] = previous.t[j];
    problem.AddResidualBlock(Joints3dCost::Create(rig, target, w.joints_3d), nullptr, x.global.data(), x.body.data(),
                             x.betas.data());
  };
  auto add_hand_meshes = [&](ceres::Problem& problem) {
    // The hand module's mesh: the regressed pose's hands around their wrists.
    const Posed<double> regressed = pose_of(rig, x0);
    for (int side = 0; side < 2; ++side) {
      if (!(side == 0 ? in.left_hand_regressed : in.right_hand_regressed)) continue;
      std::array<Vec3, kHandSamples> target;
      for (int i = 0; i < kHandSamples; ++i)
        target[i] = skin_vertex(rig, regressed, rig.hand_samples[side][i], x0.betas.data(), x0.expression.data()) -
                    regressed.t[HandMeshCost::wrist(side)];
      problem.AddResidualBlock(HandMeshCost::Create(rig, side, target, w.mesh), nullptr, x.global.data(), x.body.data(),
                               side == 0 ? x.left.data() : x.right.data(), x.betas.data());
    }
  };
  auto solve = [&](ceres::Problem& problem, int iterations) {
    ceres::Solver::Options options;
    options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;  // 172 parameters: J^T J is small and dense
    options.max_num_iterations = iterations;
    options.num_threads = 1;  // deterministic
    options.logging_type = ceres::SILENT;
    const double spent = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    options.max_solver_time_in_seconds = std::max(0.05, o.time_budget_s - spent);
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    result.iterations += int(summary.iterations.size());
    if (std::getenv("VKMOCAP_FIT_REPORT"))
      std::fprintf(stderr, "fit: %zu iterations, jacobians %.1f ms, residuals %.1f ms, linear solver %.1f ms, total %.1f ms\n",
                   summary.iterations.size(), summary.jacobian_evaluation_time_in_seconds * 1e3,
                   summary.residual_evaluation_time_in_seconds * 1e3, summary.linear_solver_time_in_seconds * 1e3,
                   summary.total_time_in_seconds * 1e3);
  };

  for (const Stage& stage : kStages) {
    if (stage.only_without_regression && in.regressed) continue;
    ceres::Problem problem;
    add_keypoints(problem, stage.body_keypoints_only, stage.coarse_2d ? coarse_unit_px : 1.0);
    if (stage.priors_and_world) add_priors_and_world(problem);
    if (stage.stay_near_previous) add_stay_near_previous(problem);
    if (stage.hand_meshes && in.regressed) add_hand_meshes(problem);
    if (stage.hold_hands)
      for (double* block : {x.left.data(), x.right.data()}) problem.SetParameterBlockConstant(block);
    if (stage.camera_and_global_only)
      for (double* block : {x.body.data(), x.left.data(), x.right.data(), x.jaw.data(), x.betas.data(), x.expression.data()})
        if (problem.HasParameterBlock(block)) problem.SetParameterBlockConstant(block);
    solve(problem, stage.iterations(o));
    if (stage.ends_stage1) result.stage1_error_px = mean_error(rig, x, kp);
  }
  result.stage2_error_px = mean_error(rig, x, kp);
  result.data_cost = data_cost(rig, x, in, kp, w);
  result.params = to_result(x);
  result.camera = {x.camera[0], x.camera[1], x.camera[2]};
  result.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace

FitResult BodyFitter::fit(const FitInput& in, const FitOptions& o) const {
  const auto start = std::chrono::steady_clock::now();
  if (in.regressed) return fit_from(*rig_, in, o, parameters_of(*in.regressed), start);
  // No pose to start from: from the mean pose the arms start stretched out,
  // and a limb that must come down can settle the wrong way round (a
  // forearm's depth, which 2D keypoints cannot tell, or a leg folded) and
  // stay there: the 3D points' robust term hardly pulls at 3.5 times its
  // scale. Most people's arms hang. Both starts, each with half the time
  // budget; the arms-down result where it explains the detections clearly
  // better (where the two are close, the mean pose's, as before: fits of
  // similar cost differ in what the data cannot tell, and a choice between
  // them by a hair would only flip from frame to frame).
  constexpr double kClearlyBetter = 0.8;
  FitOptions half = o;
  half.time_budget_s = o.time_budget_s / 2;
  FitResult best = fit_from(*rig_, in, half, cold_start(ColdStart::mean_pose), start);
  FitResult other = fit_from(*rig_, in, half, cold_start(ColdStart::arms_down), std::chrono::steady_clock::now());
  const int iterations = best.iterations + other.iterations;
  if (other.data_cost < kClearlyBetter * best.data_cost) best = std::move(other);
  best.iterations = iterations;
  best.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return best;
}

}  // namespace vkm::host::fit
