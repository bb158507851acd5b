#include "host/body_fitter.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <array>
#include <chrono>
#include <cmath>

#include "smplx/forward.hpp"
#include "smplx/parts.hpp"

namespace vkm::host {

namespace {

constexpr int kJoints = 55, kBetas = 10, kPoints = 118;
constexpr int kHandSampleStep = 8;
constexpr int kHandSamples = (smplx::kHandVertices + kHandSampleStep - 1) / kHandSampleStep;  // 98
constexpr int kLeftWrist = 20, kRightWrist = 21;

using Vec3 = Eigen::Vector3d;

}  // namespace

// The model reduced to what the costs read: rest joints as a linear function
// of beta, and the few vertices the keypoints and hand samples use, each with
// its shape directions and (at most four) skinning weights.
struct BodyFitter::Rig {
  std::array<int, kJoints> parents{};
  Eigen::Matrix<double, kJoints * 3, 1> joints0;
  Eigen::Matrix<double, kJoints * 3, kBetas> joint_dirs;
  Eigen::Matrix<double, 45, 1> hand_mean_left, hand_mean_right;
  struct Vertex {
    Vec3 rest;
    Eigen::Matrix<double, 3, kBetas> dirs;
    std::vector<std::pair<int, double>> weights;
  };
  std::vector<Vertex> vertices;
  struct Point {
    int joint = -1;                      // a joint, or
    std::array<int, 3> vertex{-1, -1, -1};  // rig vertices with barycentric weights
    std::array<double, 3> bary{1, 0, 0};
  };
  std::array<Point, kPoints> points;
  std::array<std::array<int, kHandSamples>, 2> hand_samples{};  // rig vertices; [0] left, [1] right

  int add_vertex(const smplx::Model& m, int v) {
    Vertex x;
    x.rest = m.v_template.row(v).transpose();
    const int nb = std::min(kBetas, m.num_betas());
    x.dirs.setZero();
    for (int c = 0; c < 3; ++c) x.dirs.row(c).head(nb) = m.shapedirs.row(v * 3 + c).head(nb);
    for (smplx::Model::Sparse::InnerIterator it(m.weights, v); it; ++it) x.weights.emplace_back(int(it.col()), it.value());
    std::sort(x.weights.begin(), x.weights.end(), [](auto& a, auto& b) { return a.second > b.second; });
    if (x.weights.size() > 4) x.weights.resize(4);
    double total = 0;
    for (auto& w : x.weights) total += w.second;
    for (auto& w : x.weights) w.second /= total;
    vertices.push_back(std::move(x));
    return int(vertices.size()) - 1;
  }
};

namespace {

template <class T>
using M3 = Eigen::Matrix<T, 3, 3>;
template <class T>
using V3 = Eigen::Matrix<T, 3, 1>;

template <class T>
M3<T> rotation(const T* aa) {
  T r[9];
  ceres::AngleAxisToRotationMatrix(aa, ceres::RowMajorAdapter3x3(r));
  M3<T> m;
  for (int i = 0; i < 9; ++i) m(i / 3, i % 3) = r[i];
  return m;
}

// The skeleton posed: world rotation and position of every joint, and the rest joints.
template <class T>
struct Posed {
  std::array<M3<T>, kJoints> R;
  std::array<V3<T>, kJoints> t, rest;
};

// Local rotations: 0 global, 1..21 body, 22 jaw, 23-24 eyes (fixed), 25..39
// left hand, 40..54 right hand (FrankMocap: relative to the mean hand pose).
template <class T>
Posed<T> pose_rig(const BodyFitter::Rig& rig, const T* global, const T* body, const T* left, const T* right,
                  const T* jaw, const T* betas) {
  Posed<T> p;
  for (int j = 0; j < kJoints; ++j) {
    V3<T> r;
    for (int c = 0; c < 3; ++c) {
      T v = T(rig.joints0[j * 3 + c]);
      for (int b = 0; b < kBetas; ++b) v += T(rig.joint_dirs(j * 3 + c, b)) * betas[b];
      r[c] = v;
    }
    p.rest[j] = r;
  }
  for (int j = 0; j < kJoints; ++j) {
    T aa[3] = {T(0), T(0), T(0)};
    for (int c = 0; c < 3; ++c) {
      if (j == 0) aa[c] = global[c];
      else if (j <= 21) aa[c] = body[(j - 1) * 3 + c];
      else if (j == 22) aa[c] = jaw[c];
      else if (j >= 25 && j < 40) aa[c] = left[(j - 25) * 3 + c] + T(rig.hand_mean_left[(j - 25) * 3 + c]);
      else if (j >= 40) aa[c] = right[(j - 40) * 3 + c] + T(rig.hand_mean_right[(j - 40) * 3 + c]);
    }
    const M3<T> local = rotation(aa);
    const int parent = rig.parents[j];
    if (parent < 0) {
      p.R[j] = local, p.t[j] = p.rest[j];
    } else {
      p.R[j] = p.R[parent] * local;
      p.t[j] = p.R[parent] * (p.rest[j] - p.rest[parent]) + p.t[parent];
    }
  }
  return p;
}

template <class T>
V3<T> skin_vertex(const BodyFitter::Rig& rig, const Posed<T>& p, int v, const T* betas) {
  const BodyFitter::Rig::Vertex& x = rig.vertices[v];
  V3<T> shaped;
  for (int c = 0; c < 3; ++c) {
    T s = T(x.rest[c]);
    for (int b = 0; b < kBetas; ++b) s += T(x.dirs(c, b)) * betas[b];
    shaped[c] = s;
  }
  V3<T> out = V3<T>::Zero();
  for (auto [j, w] : x.weights) out += T(w) * (p.R[j] * (shaped - p.rest[j]) + p.t[j]);
  return out;
}

template <class T>
V3<T> point(const BodyFitter::Rig& rig, const Posed<T>& p, int k, const T* betas) {
  const BodyFitter::Rig::Point& pt = rig.points[k];
  if (pt.joint >= 0) return p.t[pt.joint];
  V3<T> out = V3<T>::Zero();
  for (int i = 0; i < 3; ++i)
    if (pt.vertex[i] >= 0) out += T(pt.bary[i]) * skin_vertex(rig, p, pt.vertex[i], betas);
  return out;
}

// F_2d: sum_k c_k rho(|s * X_k,xy + t - x_k|) with Geman-McClure rho(e) =
// sigma^2 e^2 / (e^2 + sigma^2); each keypoint's two residuals square-sum to it.
struct KeypointCost {
  const BodyFitter::Rig& rig;
  std::array<Eigen::Vector2d, kPoints> target;
  std::array<double, kPoints> weight;  // confidence x group weight (0: missing)
  double sigma;

  template <class T>
  bool operator()(const T* global, const T* body, const T* left, const T* right, const T* jaw, const T* betas,
                  const T* camera, T* residual) const {
    const Posed<T> p = pose_rig(rig, global, body, left, right, jaw, betas);
    for (int k = 0; k < kPoints; ++k) {
      if (weight[k] <= 0) {
        residual[2 * k] = residual[2 * k + 1] = T(0);
        continue;
      }
      const V3<T> X = point(rig, p, k, betas);
      const T ex = camera[0] * X[0] + camera[1] - target[k].x(), ey = camera[0] * X[1] + camera[2] - target[k].y();
      const T robust = T(std::sqrt(weight[k]) * sigma) / sqrt(ex * ex + ey * ey + T(sigma * sigma));
      residual[2 * k] = robust * ex, residual[2 * k + 1] = robust * ey;
    }
    return true;
  }
};

// F_mesh: the body's hand vertices around its wrist against the hand module's
// hand mesh placed at the same wrist.
struct HandMeshCost {
  const BodyFitter::Rig& rig;
  int side;  // 0 left, 1 right
  std::array<Vec3, kHandSamples> target;  // relative to the wrist joint
  double weight;

  template <class T>
  bool operator()(const T* global, const T* body, const T* hand, const T* betas, T* residual) const {
    const T zero[45] = {};
    const Posed<T> p = side == 0 ? pose_rig(rig, global, body, hand, zero, zero, betas)
                                 : pose_rig(rig, global, body, zero, hand, zero, betas);
    const V3<T>& wrist = p.t[side == 0 ? kLeftWrist : kRightWrist];
    for (int i = 0; i < kHandSamples; ++i) {
      const V3<T> v = skin_vertex(rig, p, rig.hand_samples[side][i], betas) - wrist;
      for (int c = 0; c < 3; ++c) residual[i * 3 + c] = T(std::sqrt(weight)) * (v[c] - T(target[i][c]));
    }
    return true;
  }
};

// F_3d (stage 2): the 22 body joints stay near stage 1's.
struct Joints3dCost {
  const BodyFitter::Rig& rig;
  std::array<Vec3, 22> target;
  double weight;

  template <class T>
  bool operator()(const T* global, const T* body, const T* betas, T* residual) const {
    const T zero[45] = {};
    const Posed<T> p = pose_rig(rig, global, body, zero, zero, zero, betas);
    for (int j = 0; j < 22; ++j)
      for (int c = 0; c < 3; ++c) residual[j * 3 + c] = T(std::sqrt(weight)) * (p.t[j][c] - T(target[j][c]));
    return true;
  }
};

// weight * (x - x0): shape toward zero, poses toward where they started.
template <int N>
struct DeviationCost {
  Eigen::Matrix<double, N, 1> start;
  double weight;
  template <class T>
  bool operator()(const T* x, T* residual) const {
    for (int i = 0; i < N; ++i) residual[i] = T(std::sqrt(weight)) * (x[i] - T(start[i]));
    return true;
  }
};

// Elbows and knees bend one way (SMPLify's angle prior, as a hinge): left
// elbow y, right elbow y, left knee x, right knee x of the body pose.
struct BendLimitCost {
  double weight;
  template <class T>
  bool operator()(const T* body, T* residual) const {
    constexpr int index[4] = {17 * 3 + 1, 18 * 3 + 1, 3 * 3 + 0, 4 * 3 + 0};
    constexpr double sign[4] = {1, -1, -1, -1};
    for (int i = 0; i < 4; ++i) {
      const T v = T(sign[i]) * body[index[i]];
      residual[i] = T(std::sqrt(weight)) * (v > T(0) ? v : T(0));
    }
    return true;
  }
};

struct Parameters {
  std::array<double, 3> global{}, jaw{}, camera{};
  std::array<double, 63> body{};
  std::array<double, 45> left{}, right{};
  std::array<double, kBetas> betas{};
};

}  // namespace

int BodyFitter::keypoint_index(int k) { return k < 67 ? k : 67 + 17 + (k - 67); }

BodyFitter::BodyFitter(const smplx::Model& m) : rig_(std::make_unique<Rig>()) {
  Rig& r = *rig_;
  for (int j = 0; j < kJoints; ++j) r.parents[j] = m.parents[j];
  const int nb = std::min(kBetas, m.num_betas());
  const Eigen::MatrixXd J = m.joint_regressor * m.v_template;  // 55 x 3
  r.joint_dirs.setZero();
  for (int j = 0; j < kJoints; ++j)
    for (int c = 0; c < 3; ++c) {
      r.joints0[j * 3 + c] = J(j, c);
      for (int b = 0; b < nb; ++b) {
        double s = 0;
        for (smplx::Model::Sparse::InnerIterator it(m.joint_regressor, j); it; ++it)
          s += it.value() * m.shapedirs(it.col() * 3 + c, b);
        r.joint_dirs(j * 3 + c, b) = s;
      }
    }
  r.hand_mean_left = m.hands_mean_left, r.hand_mean_right = m.hands_mean_right;
  const std::vector<int> rows = smplx::openpose_joint_map(false);
  for (int k = 0; k < kPoints; ++k) {
    const int row = rows[k];
    Rig::Point& p = r.points[k];
    if (row < kJoints) {
      p.joint = row;
    } else if (row < kJoints + int(smplx::kExtraJointVertices.size())) {
      p.vertex[0] = r.add_vertex(m, smplx::kExtraJointVertices[row - kJoints]);
    } else {
      const int l = row - kJoints - int(smplx::kExtraJointVertices.size());
      for (int i = 0; i < 3; ++i) {
        p.vertex[i] = r.add_vertex(m, m.faces(m.landmark_faces[l], i));
        p.bary[i] = m.landmark_bary(l, i);
      }
    }
  }
  for (int side = 0; side < 2; ++side) {
    const smplx::HandPart hand = smplx::hand_part(m, side == 0 ? smplx::Side::left : smplx::Side::right);
    for (int i = 0; i < kHandSamples; ++i) r.hand_samples[side][i] = r.add_vertex(m, hand.vertices[i * kHandSampleStep]);
  }
}

BodyFitter::~BodyFitter() = default;

namespace {

Parameters start_parameters(const FitInput& in) {
  Parameters x;
  if (in.regressed) {
    const CopyPasteResult& c = *in.regressed;
    for (int i = 0; i < 3; ++i) x.global[i] = c.global_orient[i];
    for (int i = 0; i < 63; ++i) x.body[i] = c.body_pose[i];
    for (int i = 0; i < 45; ++i) x.left[i] = c.left_hand_pose[i], x.right[i] = c.right_hand_pose[i];
    for (int i = 0; i < kBetas; ++i) x.betas[i] = c.betas[i];
  } else {
    x.global = {M_PI, 0, 0};  // upright, facing the camera: model y up is image y down
  }
  return x;
}

CopyPasteResult to_result(const Parameters& x) {
  CopyPasteResult c{};
  for (int i = 0; i < 3; ++i) c.global_orient[i] = float(x.global[i]);
  for (int i = 0; i < 63; ++i) c.body_pose[i] = float(x.body[i]);
  for (int i = 0; i < 45; ++i) c.left_hand_pose[i] = float(x.left[i]), c.right_hand_pose[i] = float(x.right[i]);
  for (int i = 0; i < kBetas; ++i) c.betas[i] = float(x.betas[i]);
  c.body_pose_72.setZero();
  c.body_pose_72.head(3) = c.global_orient;
  c.body_pose_72.segment(3, 63) = c.body_pose;
  c.right_wrist_local = c.left_wrist_local = Eigen::Matrix3f::Identity();
  return c;
}

Eigen::Matrix<double, Eigen::Dynamic, 2> project_points(const BodyFitter::Rig& rig, const Parameters& x,
                                                         const std::array<double, 3>& camera) {
  const Posed<double> p = pose_rig(rig, x.global.data(), x.body.data(), x.left.data(), x.right.data(), x.jaw.data(),
                                   x.betas.data());
  Eigen::Matrix<double, Eigen::Dynamic, 2> out(kPoints, 2);
  for (int k = 0; k < kPoints; ++k) {
    const Vec3 X = point(rig, p, k, x.betas.data());
    out(k, 0) = camera[0] * X[0] + camera[1], out(k, 1) = camera[0] * X[1] + camera[2];
  }
  return out;
}

double mean_error(const BodyFitter::Rig& rig, const Parameters& x, const std::vector<Keypoint>& kp) {
  const auto proj = project_points(rig, x, x.camera);
  double total = 0;
  int n = 0;
  for (int k = 0; k < kPoints; ++k) {
    const Keypoint& t = kp[BodyFitter::keypoint_index(k)];
    if (t.confidence <= 0.3f) continue;
    total += std::hypot(proj(k, 0) - t.x, proj(k, 1) - t.y);
    ++n;
  }
  return n ? total / n : 0;
}

// Scale and translation that put the model's torso (neck, mid-hip, shoulders, hips) on the detected one.
std::array<double, 3> torso_camera(const BodyFitter::Rig& rig, const Parameters& x, const std::vector<Keypoint>& kp) {
  const auto model = project_points(rig, x, {1, 0, 0});
  std::vector<int> torso;
  for (int k : {1, 8, 2, 5, 9, 12})
    if (kp[k].confidence > 0.3f) torso.push_back(k);
  if (torso.size() < 2) {  // any two points will do
    torso.clear();
    for (int k = 0; k < 25; ++k)
      if (kp[k].confidence > 0.3f) torso.push_back(k);
  }
  if (torso.size() < 2) return {1, 0, 0};
  Eigen::Vector2d mc(0, 0), ic(0, 0);
  for (int k : torso) mc += model.row(k).transpose(), ic += Eigen::Vector2d(kp[k].x, kp[k].y);
  mc /= double(torso.size()), ic /= double(torso.size());
  double num = 0, den = 0;
  for (int k : torso) {
    const Eigen::Vector2d m = model.row(k).transpose() - mc, i = Eigen::Vector2d(kp[k].x, kp[k].y) - ic;
    num += m.norm() * i.norm(), den += m.squaredNorm();
  }
  const double s = den > 0 ? num / den : 1;
  return {s, ic.x() - s * mc.x(), ic.y() - s * mc.y()};
}

}  // namespace

Eigen::Matrix<double, Eigen::Dynamic, 2> BodyFitter::project(const CopyPasteResult& c, const Eigen::Vector3d& camera) const {
  FitInput in;
  in.regressed = c;
  Parameters x = start_parameters(in);
  return project_points(*rig_, x, {camera[0], camera[1], camera[2]});
}

FitResult BodyFitter::fit(const FitInput& in, const FitOptions& o) const {
  const auto start = std::chrono::steady_clock::now();
  const Rig& rig = *rig_;
  const FitWeights& w = o.weights;
  std::vector<Keypoint> kp = in.keypoints;
  kp.resize(kOpenPoseKeypoints);
  Parameters x = start_parameters(in);
  const Parameters x0 = x;
  if (in.camera) x.camera = {(*in.camera)[0], (*in.camera)[1], (*in.camera)[2]};
  else x.camera = torso_camera(rig, x, kp);

  FitResult result;
  result.initial_error_px = mean_error(rig, x, kp);

  auto keypoint_cost = [&]() {
    auto* cost = new KeypointCost{rig, {}, {}, w.sigma_px};
    for (int k = 0; k < kPoints; ++k) {
      const Keypoint& t = kp[keypoint_index(k)];
      cost->target[k] = {t.x, t.y};
      const double group = k >= 67 ? w.face : 1.0;
      cost->weight[k] = t.confidence > 0.05f ? w.keypoints * group * t.confidence : 0;
    }
    return new ceres::AutoDiffCostFunction<KeypointCost, 2 * kPoints, 3, 63, 45, 45, 3, kBetas, 3>(cost);
  };
  auto add_priors = [&](ceres::Problem& problem) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<DeviationCost<kBetas>, kBetas, kBetas>(
                                 new DeviationCost<kBetas>{Eigen::Matrix<double, kBetas, 1>::Zero(), w.shape}),
                             nullptr, x.betas.data());
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<DeviationCost<63>, 63, 63>(
                                 new DeviationCost<63>{Eigen::Map<const Eigen::Matrix<double, 63, 1>>(x0.body.data()), w.pose}),
                             nullptr, x.body.data());
    for (auto [hand, hand0] : {std::pair{x.left.data(), x0.left.data()}, std::pair{x.right.data(), x0.right.data()}})
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<DeviationCost<45>, 45, 45>(
                                   new DeviationCost<45>{Eigen::Map<const Eigen::Matrix<double, 45, 1>>(hand0), w.hand_pose}),
                               nullptr, hand);
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<DeviationCost<3>, 3, 3>(
                                 new DeviationCost<3>{Eigen::Vector3d::Zero(), w.pose}),
                             nullptr, x.jaw.data());
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<BendLimitCost, 4, 63>(new BendLimitCost{w.bend_limit}), nullptr,
                             x.body.data());
  };
  auto add_keypoints = [&](ceres::Problem& problem) {
    problem.AddResidualBlock(keypoint_cost(), nullptr, x.global.data(), x.body.data(), x.left.data(), x.right.data(),
                             x.jaw.data(), x.betas.data(), x.camera.data());
  };
  auto solve = [&](ceres::Problem& problem, int iterations) {
    ceres::Solver::Options options;
    options.linear_solver_type = ceres::DENSE_QR;
    options.max_num_iterations = iterations;
    options.num_threads = 1;  // deterministic
    options.logging_type = ceres::SILENT;
    const double spent = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    options.max_solver_time_in_seconds = std::max(0.05, o.time_budget_s - spent);
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    result.iterations += int(summary.iterations.size());
  };

  // Stage 0 (no regression to start from): camera and global orientation on the keypoints alone.
  if (!in.regressed) {
    ceres::Problem problem;
    add_keypoints(problem);
    for (double* block : {x.body.data(), x.left.data(), x.right.data(), x.jaw.data(), x.betas.data()})
      problem.SetParameterBlockConstant(block);
    solve(problem, 10);
  }
  // Stage 1: F_2d + F_pri.
  {
    ceres::Problem problem;
    add_keypoints(problem);
    add_priors(problem);
    solve(problem, o.stage1_iterations);
  }
  result.stage1_error_px = mean_error(rig, x, kp);
  // Stage 2: + F_mesh (hands the hand module saw) + F_3d.
  {
    const Parameters x1 = x;
    ceres::Problem problem;
    add_keypoints(problem);
    add_priors(problem);
    const Posed<double> p1 = pose_rig(rig, x1.global.data(), x1.body.data(), x1.left.data(), x1.right.data(), x1.jaw.data(),
                                      x1.betas.data());
    auto* joints = new Joints3dCost{rig, {}, w.joints_3d};
    for (int j = 0; j < 22; ++j) joints->target[j] = p1.t[j];
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Joints3dCost, 66, 3, 63, kBetas>(joints), nullptr,
                             x.global.data(), x.body.data(), x.betas.data());
    if (in.regressed)
      for (int side = 0; side < 2; ++side) {
        if (!(side == 0 ? in.left_hand_regressed : in.right_hand_regressed)) continue;
        // The hand module's mesh: the regressed pose's hand around its wrist.
        const Posed<double> pr = pose_rig(rig, x0.global.data(), x0.body.data(), x0.left.data(), x0.right.data(),
                                          x0.jaw.data(), x0.betas.data());
        auto* mesh = new HandMeshCost{rig, side, {}, w.mesh};
        for (int i = 0; i < kHandSamples; ++i)
          mesh->target[i] = skin_vertex(rig, pr, rig.hand_samples[side][i], x0.betas.data()) - pr.t[side == 0 ? kLeftWrist : kRightWrist];
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<HandMeshCost, 3 * kHandSamples, 3, 63, 45, kBetas>(mesh),
                                 nullptr, x.global.data(), x.body.data(), side == 0 ? x.left.data() : x.right.data(),
                                 x.betas.data());
      }
    solve(problem, o.stage2_iterations);
  }
  result.stage2_error_px = mean_error(rig, x, kp);
  result.params = to_result(x);
  result.camera = {x.camera[0], x.camera[1], x.camera[2]};
  result.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace vkm::host
