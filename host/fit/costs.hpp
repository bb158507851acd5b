#pragma once
// The optimiser's cost terms as Ceres functors, each with a Create() that
// builds its automatically differentiated cost function (residual count and
// parameter block sizes written once, here). Parameter blocks, in this order
// wherever they appear: global orientation (3), body pose (63), a third block
// (jaw 3 or a hand pose 45), betas (kBetas), camera (s, tx, ty).
#include <ceres/ceres.h>

#include <cmath>
#include <memory>
#include <vector>

#include "host/fit/fit_options.hpp"
#include "host/fit/rig.hpp"
#include "host/person.hpp"

namespace vkm::host::fit {

// OpenPose index (0..136) of each of the 118 model keypoints (the face contour, 17 points, is skipped).
inline int openpose_index(int model_point) { return model_point < 67 ? model_point : 67 + 17 + (model_point - 67); }

// F_2d: sum_k c_k rho(|s * X_k,xy + t - x_k| / u) with Geman-McClure rho(e) =
// sigma^2 e^2 / (e^2 + sigma^2); each keypoint's two residuals square-sum to
// it. u is the unit of error in pixels: 1, or more on a large person in the
// fit's coarse stages (FitWeights::coarse_px_per_m). One cost per group of keypoints (body, each hand, face), so that each
// differentiates only by the parameters its points depend on: the third block
// is the jaw for body and face, the hand's pose for a hand.
template <int kCount>
struct KeypointCost {
  const Rig& rig;
  int first = 0;  // the group: model points first .. first + kCount - 1
  int side = -1;  // -1: body or face (third block = jaw); 0 / 1: left / right hand
  std::array<Eigen::Vector2d, kCount> target{};
  std::array<double, kCount> weight{};  // confidence x group weight (0: missing)
  double sigma = 40;   // in units of error
  double unit_px = 1;  // u: image pixels per unit of error
  std::array<bool, kJoints> need{};

  // `keypoints` in OpenPose order; face points (model points 67 on) weigh w.face.
  static ceres::CostFunction* Create(const Rig& rig, int first, int side, const std::vector<Keypoint>& keypoints,
                                     const FitWeights& w, double unit_px) {
    KeypointCost* cost = make(rig, first, side, keypoints, w, unit_px);
    if (side < 0) return new ceres::AutoDiffCostFunction<KeypointCost, 2 * kCount, 3, 63, 3, kBetas, 3>(cost);
    return new ceres::AutoDiffCostFunction<KeypointCost, 2 * kCount, 3, 63, 45, kBetas, 3>(cost);
  }
  static KeypointCost* make(const Rig& rig, int first, int side, const std::vector<Keypoint>& keypoints, const FitWeights& w,
                            double unit_px) {
    auto* cost = new KeypointCost{rig, first, side};
    cost->sigma = w.sigma_px;
    cost->unit_px = unit_px;
    std::vector<int> ids;
    for (int i = 0; i < kCount; ++i) {
      const int k = first + i;
      ids.push_back(k);
      const Keypoint& t = keypoints[std::size_t(openpose_index(k))];
      cost->target[i] = {t.x, t.y};
      const double group = k >= 67 ? w.face : 1.0;
      cost->weight[i] = t.confidence > 0.05f ? w.keypoints * group * t.confidence : 0;
    }
    cost->need = rig.joints_for(ids, {});
    return cost;
  }

  template <class T>
  bool operator()(const T* global, const T* body, const T* third, const T* betas, const T* camera, T* residual) const {
    return evaluate(global, body, third, betas, camera, static_cast<const T*>(nullptr), residual);
  }
  // With `expression` (kExpressions values, or null for the neutral face).
  template <class T>
  bool evaluate(const T* global, const T* body, const T* third, const T* betas, const T* camera, const T* expression,
                T* residual) const {
    const T zero[45] = {};
    const Posed<T> p = pose_rig(rig, global, body, side == 0 ? third : zero, side == 1 ? third : zero,
                                side < 0 ? third : zero, betas, need, expression);
    for (int i = 0; i < kCount; ++i) {
      residual[2 * i] = residual[2 * i + 1] = T(0);
      if (weight[i] <= 0) continue;
      const V3<T> X = point(rig, p, first + i, betas, expression);
      const T ex = (camera[0] * X[0] + camera[1] - target[i].x()) / unit_px,
              ey = (camera[0] * X[1] + camera[2] - target[i].y()) / unit_px;
      const T robust = T(std::sqrt(weight[i]) * sigma) / sqrt(ex * ex + ey * ey + T(sigma * sigma));
      residual[2 * i] = robust * ex, residual[2 * i + 1] = robust * ey;
    }
    return true;
  }
};

// FM-OPT's face term: the 51 face landmarks with the jaw and the expression
// free (the face stage then refines both from the full face points, starting
// here). Blocks: global, body, jaw, betas, camera, expression (kExpressions).
struct FaceKeypointCost {
  std::unique_ptr<KeypointCost<51>> points;
  static ceres::CostFunction* Create(const Rig& rig, int first, const std::vector<Keypoint>& keypoints, const FitWeights& w,
                                     double unit_px) {
    auto* cost = new FaceKeypointCost{
        std::unique_ptr<KeypointCost<51>>(KeypointCost<51>::make(rig, first, -1, keypoints, w, unit_px))};
    return new ceres::AutoDiffCostFunction<FaceKeypointCost, 2 * 51, 3, 63, 3, kBetas, 3, kExpressions>(cost);
  }
  template <class T>
  bool operator()(const T* global, const T* body, const T* jaw, const T* betas, const T* camera, const T* expression,
                  T* residual) const {
    return points->evaluate(global, body, jaw, betas, camera, expression, residual);
  }
};

// F_world: sum_k c_k rho_3d(|(X_k - X_midhip) - W_k|) over the BODY_25
// points, W_k the detector's 3D points relative to its mid-hip, rho
// Geman-McClure with a scale in metres. Blocks: global, body, jaw, betas.
struct WorldCost {
  static constexpr int kMidHip = 8;  // BODY_25
  const Rig& rig;
  std::array<Vec3, 25> target{};
  std::array<double, 25> weight{};
  double sigma = 0.1;
  std::array<bool, kJoints> need{};

  static ceres::CostFunction* Create(const Rig& rig, const std::vector<Eigen::Vector3f>& world,
                                     const std::vector<Keypoint>& keypoints, const FitWeights& w) {
    auto* cost = new WorldCost{rig};
    cost->sigma = w.world_sigma_m;
    std::vector<int> ids;
    for (int k = 0; k < 25; ++k) {
      ids.push_back(k);
      cost->target[k] = world[std::size_t(k)].cast<double>();
      cost->weight[k] = keypoints[std::size_t(k)].confidence > 0.3f ? w.world * keypoints[std::size_t(k)].confidence : 0;
    }
    cost->need = rig.joints_for(ids, {});
    return new ceres::AutoDiffCostFunction<WorldCost, 75, 3, 63, 3, kBetas>(cost);
  }

  template <class T>
  bool operator()(const T* global, const T* body, const T* jaw, const T* betas, T* residual) const {
    const T zero[45] = {};
    const Posed<T> p = pose_rig(rig, global, body, zero, zero, jaw, betas, need);
    const V3<T> hip = point(rig, p, kMidHip, betas);
    for (int k = 0; k < 25; ++k) {
      const V3<T> e = point(rig, p, k, betas) - hip - target[k].cast<T>();
      const T robust = T(std::sqrt(weight[k]) * sigma) / sqrt(e.squaredNorm() + T(sigma * sigma));
      for (int c = 0; c < 3; ++c) residual[3 * k + c] = weight[k] > 0 ? robust * e[c] : T(0);
    }
    return true;
  }
};

// F_mesh: the body's hand vertices around its wrist against the hand module's
// hand mesh placed at the same wrist. Blocks: global, body, that hand, betas.
struct HandMeshCost {
  const Rig& rig;
  int side;  // 0 left, 1 right
  std::array<Vec3, kHandSamples> target;  // relative to the wrist joint
  double weight;
  std::array<bool, kJoints> need;

  static int wrist(int side) { return side == 0 ? smplx::kLeftWrist : smplx::kRightWrist; }

  static ceres::CostFunction* Create(const Rig& rig, int side, const std::array<Vec3, kHandSamples>& target,
                                     double weight) {
    auto* cost = new HandMeshCost{rig, side, target, weight, {}};
    cost->need = rig.joints_for({}, std::vector<int>(rig.hand_samples[side].begin(), rig.hand_samples[side].end()));
    cost->need[wrist(side)] = true;
    return new ceres::AutoDiffCostFunction<HandMeshCost, 3 * kHandSamples, 3, 63, 45, kBetas>(cost);
  }

  template <class T>
  bool operator()(const T* global, const T* body, const T* hand, const T* betas, T* residual) const {
    const T zero[45] = {};
    const Posed<T> p = side == 0 ? pose_rig(rig, global, body, hand, zero, zero, betas, need)
                                 : pose_rig(rig, global, body, zero, hand, zero, betas, need);
    const V3<T>& w = p.t[wrist(side)];
    for (int i = 0; i < kHandSamples; ++i) {
      const V3<T> v = skin_vertex(rig, p, rig.hand_samples[side][i], betas) - w;
      for (int c = 0; c < 3; ++c) residual[i * 3 + c] = T(std::sqrt(weight)) * (v[c] - T(target[i][c]));
    }
    return true;
  }
};

// F_3d (stage 2): the body joints (pelvis .. right wrist) stay near where an
// earlier stage left them. Blocks: global, body, betas.
struct Joints3dCost {
  static constexpr int kCount = smplx::kRightWrist + 1;  // 22
  const Rig& rig;
  std::array<Vec3, kCount> target;
  double weight;

  static ceres::CostFunction* Create(const Rig& rig, const std::array<Vec3, kCount>& target, double weight) {
    return new ceres::AutoDiffCostFunction<Joints3dCost, 3 * kCount, 3, 63, kBetas>(new Joints3dCost{rig, target, weight});
  }

  template <class T>
  bool operator()(const T* global, const T* body, const T* betas, T* residual) const {
    const T zero[45] = {};
    std::array<bool, kJoints> need{};
    for (int j = 0; j < kCount; ++j) need[j] = true;
    const Posed<T> p = pose_rig(rig, global, body, zero, zero, zero, betas, need);
    for (int j = 0; j < kCount; ++j)
      for (int c = 0; c < 3; ++c) residual[j * 3 + c] = T(std::sqrt(weight)) * (p.t[j][c] - T(target[j][c]));
    return true;
  }
};

// weight_i (x_i - x0_i): shape toward zero, poses toward where they started.
template <int N>
struct DeviationCost {
  using Vector = Eigen::Matrix<double, N, 1>;
  Vector start, weight;

  static ceres::CostFunction* Create(const Vector& start, const Vector& weight) {
    return new ceres::AutoDiffCostFunction<DeviationCost, N, N>(new DeviationCost{start, weight});
  }
  static ceres::CostFunction* Create(const Vector& start, double weight) {
    return Create(start, Vector::Constant(weight));
  }

  template <class T>
  bool operator()(const T* x, T* residual) const {
    for (int i = 0; i < N; ++i) residual[i] = T(std::sqrt(weight[i])) * (x[i] - T(start[i]));
    return true;
  }
};

// The body pose prior per joint: the spine, collars and wrists, which 2D
// keypoints barely see, are held three times as firmly as the limbs.
inline Eigen::Matrix<double, 63, 1> body_pose_weights(double w) {
  Eigen::Matrix<double, 63, 1> weights = Eigen::Matrix<double, 63, 1>::Constant(w);
  for (int joint : {smplx::kSpine1, smplx::kSpine2, smplx::kSpine3, smplx::kLeftCollar, smplx::kRightCollar, smplx::kLeftWrist, smplx::kRightWrist})
    weights.segment<3>((joint - 1) * 3).setConstant(3 * w);
  return weights;
}

// Elbows and knees are hinges that bend one way: SMPLify's angle prior as a
// one-sided penalty on the bending component (left elbow y, right elbow y,
// left knee x, right knee x of the body pose), plus a penalty on the two
// other components, about which these joints hardly turn. Block: body.
struct HingeCost {
  double bend_weight, off_axis_weight;

  static ceres::CostFunction* Create(double bend_weight, double off_axis_weight) {
    return new ceres::AutoDiffCostFunction<HingeCost, 12, 63>(new HingeCost{bend_weight, off_axis_weight});
  }

  template <class T>
  bool operator()(const T* body, T* residual) const {
      constexpr int joint[4] = {smplx::kLeftElbow, smplx::kRightElbow, smplx::kLeftKnee, smplx::kRightKnee};
    constexpr int axis[4] = {1, 1, 0, 0};
    constexpr double sign[4] = {1, -1, -1, -1};
    for (int i = 0; i < 4; ++i) {
      const T* aa = body + (joint[i] - 1) * 3;
      const T v = T(sign[i]) * aa[axis[i]];
      residual[3 * i] = T(std::sqrt(bend_weight)) * (v > T(0) ? v : T(0));
      residual[3 * i + 1] = T(std::sqrt(off_axis_weight)) * aa[(axis[i] + 1) % 3];
      residual[3 * i + 2] = T(std::sqrt(off_axis_weight)) * aa[(axis[i] + 2) % 3];
    }
    return true;
  }
};

// Each of N parameters within [lo, hi], softly: zero inside, sqrt(weight)
// times the distance outside (hard bounds made the solver take twice the
// time: Ceres projects its steps onto them). The jaw within kJawLow..kJawHigh
// (FM-OPT and the face stage), the eyes within +-their largest turn.
template <int N>
struct SoftLimitCost {
  double lo[N], hi[N];
  double weight;
  static ceres::CostFunction* Create(const double (&lo)[N], const double (&hi)[N], double weight) {
    auto* cost = new SoftLimitCost{{}, {}, weight};
    for (int i = 0; i < N; ++i) cost->lo[i] = lo[i], cost->hi[i] = hi[i];
    return new ceres::AutoDiffCostFunction<SoftLimitCost, N, N>(cost);
  }
  template <class T>
  bool operator()(const T* x, T* residual) const {
    for (int i = 0; i < N; ++i) {
      const T over = x[i] - T(hi[i]), under = T(lo[i]) - x[i];
      residual[i] = T(std::sqrt(weight)) * (over > T(0) ? over : under > T(0) ? under : T(0));
    }
    return true;
  }
};

// The solver options of the small problems (a face, two eyes, an arm):
// dense QR, one thread (deterministic), silent, at most `iterations`.
inline ceres::Solver::Options small_problem_options(int iterations) {
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = iterations;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  return options;
}

// F_arm (the wrist network's training data, and `vkmocap wrist`): the 21
// keypoints of one hand (model points 25..45 left, 46..66 right) at their
// targets under a fixed camera (s, tx, ty), with only that arm's shoulder
// and elbow free; every other parameter is a constant of the functor. The
// wrist joint (hand point 0) counts kWristWeight times the others: it is the
// point the hand module's position is about. Blocks: shoulder local (3), elbow local (3).
struct ArmKeypointCost {
  static constexpr int kCount = 21;
  static constexpr double kWristWeight = 10;
  const Rig& rig;
  int side;  // 0 left, 1 right
  std::array<double, 3> global, jaw, camera;
  std::array<double, 63> body;
  std::array<double, 45> left, right;
  std::array<double, kBetas> betas;
  std::array<Eigen::Vector2d, kCount> target;
  std::array<bool, kJoints> need{};

  static int first_point(int side) { return side == 0 ? 25 : 46; }
  static int shoulder(int side) { return side == 0 ? smplx::kLeftShoulder : smplx::kRightShoulder; }
  static int elbow(int side) { return side == 0 ? smplx::kLeftElbow : smplx::kRightElbow; }

  static ceres::CostFunction* Create(ArmKeypointCost* cost) {
    std::vector<int> ids;
    for (int i = 0; i < kCount; ++i) ids.push_back(first_point(cost->side) + i);
    cost->need = cost->rig.joints_for(ids, {});
    return new ceres::AutoDiffCostFunction<ArmKeypointCost, 2 * kCount, 3, 3>(cost);
  }

  template <class T>
  bool operator()(const T* shoulder_local, const T* elbow_local, T* residual) const {
    T g[3], j[3], b[63], l[45], r[45], be[kBetas];
    for (int i = 0; i < 3; ++i) g[i] = T(global[i]), j[i] = T(jaw[i]);
    for (int i = 0; i < 63; ++i) b[i] = T(body[i]);
    for (int i = 0; i < 45; ++i) l[i] = T(left[i]), r[i] = T(right[i]);
    for (int i = 0; i < kBetas; ++i) be[i] = T(betas[i]);
    for (int c = 0; c < 3; ++c) b[(shoulder(side) - 1) * 3 + c] = shoulder_local[c], b[(elbow(side) - 1) * 3 + c] = elbow_local[c];
    const Posed<T> p = pose_rig(rig, g, b, l, r, j, be, need);
    for (int i = 0; i < kCount; ++i) {
      const V3<T> X = point(rig, p, first_point(side) + i, be);
      const T w = T(i == 0 ? std::sqrt(kWristWeight) : 1.0);
      residual[2 * i] = w * (T(camera[0]) * X[0] + T(camera[1]) - T(target[i].x()));
      residual[2 * i + 1] = w * (T(camera[0]) * X[1] + T(camera[2]) - T(target[i].y()));
    }
    return true;
  }
};

}  // namespace vkm::host::fit
