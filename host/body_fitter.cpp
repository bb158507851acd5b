#include "host/body_fitter.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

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
  // A skinned point: per influencing joint j, its weight w and the weighted
  // rest position w v(beta) = rest + dirs beta, so that the posed point is
  //   sum_j R_j (w v - w J_j) + w t_j.
  // Face landmarks (barycentric points of a triangle) fold their three
  // corners into one such point exactly.
  struct Entry {
    int joint;
    double w;
    Vec3 rest;
    Eigen::Matrix<double, 3, kBetas> dirs;
  };
  struct Vertex {
    std::vector<Entry> entries;
  };
  std::vector<Vertex> vertices;
  struct Point {
    int joint = -1;   // a joint, or
    int vertex = -1;  // a rig vertex
  };
  std::array<Point, kPoints> points;
  std::array<std::array<int, kHandSamples>, 2> hand_samples{};  // rig vertices; [0] left, [1] right

  // Adds sum_i bary_i * vertex_i (skinning weights: each corner's four largest, renormalised).
  int add_point(const smplx::Model& m, const std::vector<int>& corners, const std::vector<double>& bary) {
    Vertex x;
    const int nb = std::min(kBetas, m.num_betas());
    for (std::size_t i = 0; i < corners.size(); ++i) {
      const int v = corners[i];
      std::vector<std::pair<int, double>> weights;
      for (smplx::Model::Sparse::InnerIterator it(m.weights, v); it; ++it) weights.emplace_back(int(it.col()), it.value());
      std::sort(weights.begin(), weights.end(), [](auto& a, auto& b) { return a.second > b.second; });
      if (weights.size() > 4) weights.resize(4);
      double total = 0;
      for (auto& w : weights) total += w.second;
      Eigen::Matrix<double, 3, kBetas> dirs = Eigen::Matrix<double, 3, kBetas>::Zero();
      for (int c = 0; c < 3; ++c) dirs.row(c).head(nb) = m.shapedirs.row(v * 3 + c).head(nb);
      const Vec3 rest = m.v_template.row(v).transpose();
      for (auto [j, w] : weights) {
        const double weight = bary[i] * w / total;
        auto e = std::find_if(x.entries.begin(), x.entries.end(), [&](const Entry& e) { return e.joint == j; });
        if (e == x.entries.end()) {
          x.entries.push_back({j, 0, Vec3::Zero(), Eigen::Matrix<double, 3, kBetas>::Zero()});
          e = x.entries.end() - 1;
        }
        e->w += weight, e->rest += weight * rest, e->dirs += weight * dirs;
      }
    }
    vertices.push_back(std::move(x));
    return int(vertices.size()) - 1;
  }
  int add_vertex(const smplx::Model& m, int v) { return add_point(m, {v}, {1.0}); }

  // The joints a set of points reads, with their ancestors (what pose_rig must compute).
  std::array<bool, kJoints> joints_for(const std::vector<int>& point_ids, const std::vector<int>& vertex_ids) const {
    std::array<bool, kJoints> need{};
    auto mark = [&](int j) {
      for (; j >= 0 && !need[j]; j = parents[j]) need[j] = true;
    };
    for (int k : point_ids) {
      if (points[k].joint >= 0) mark(points[k].joint);
      else for (const Entry& e : vertices[points[k].vertex].entries) mark(e.joint);
    }
    for (int v : vertex_ids)
      for (const Entry& e : vertices[v].entries) mark(e.joint);
    return need;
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
constexpr std::array<bool, kJoints> all_joints() {
  std::array<bool, kJoints> a{};
  for (bool& b : a) b = true;
  return a;
}

template <class T>
Posed<T> pose_rig(const BodyFitter::Rig& rig, const T* global, const T* body, const T* left, const T* right,
                  const T* jaw, const T* betas, const std::array<bool, kJoints>& need = all_joints()) {
  Posed<T> p;
  for (int j = 0; j < kJoints; ++j) {
    if (!need[j]) continue;
    V3<T> r;
    for (int c = 0; c < 3; ++c) {
      T v = T(rig.joints0[j * 3 + c]);
      for (int b = 0; b < kBetas; ++b) v += T(rig.joint_dirs(j * 3 + c, b)) * betas[b];
      r[c] = v;
    }
    p.rest[j] = r;
  }
  for (int j = 0; j < kJoints; ++j) {
    if (!need[j]) continue;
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
  V3<T> out = V3<T>::Zero();
  for (const BodyFitter::Rig::Entry& e : rig.vertices[v].entries) {
    V3<T> weighted;
    for (int c = 0; c < 3; ++c) {
      T s = T(e.rest[c]);
      for (int b = 0; b < kBetas; ++b) s += T(e.dirs(c, b)) * betas[b];
      weighted[c] = s - T(e.w) * p.rest[e.joint][c];
    }
    out += p.R[e.joint] * weighted + T(e.w) * p.t[e.joint];
  }
  return out;
}

template <class T>
V3<T> point(const BodyFitter::Rig& rig, const Posed<T>& p, int k, const T* betas) {
  const BodyFitter::Rig::Point& pt = rig.points[k];
  return pt.joint >= 0 ? p.t[pt.joint] : skin_vertex(rig, p, pt.vertex, betas);
}

// F_2d: sum_k c_k rho(|s * X_k,xy + t - x_k|) with Geman-McClure rho(e) =
// sigma^2 e^2 / (e^2 + sigma^2); each keypoint's two residuals square-sum to
// it. One cost per group of keypoints (body, each hand, face), so that each
// differentiates only by the parameters its points depend on: the third block
// is the jaw for body and face, the hand's pose for a hand.
template <int kCount>
struct KeypointCost {
  const BodyFitter::Rig& rig;
  int first = 0;  // the group: model points first .. first + kCount - 1
  int side = -1;  // -1: body or face (third block = jaw); 0 / 1: left / right hand
  std::array<Eigen::Vector2d, kCount> target{};
  std::array<double, kCount> weight{};  // confidence x group weight (0: missing)
  double sigma = 40;
  std::array<bool, kJoints> need{};

  template <class T>
  bool operator()(const T* global, const T* body, const T* third, const T* betas, const T* camera, T* residual) const {
    const T zero[45] = {};
    const Posed<T> p = pose_rig(rig, global, body, side == 0 ? third : zero, side == 1 ? third : zero,
                                side < 0 ? third : zero, betas, need);
    for (int i = 0; i < kCount; ++i) {
      residual[2 * i] = residual[2 * i + 1] = T(0);
      if (weight[i] <= 0) continue;
      const V3<T> X = point(rig, p, first + i, betas);
      const T ex = camera[0] * X[0] + camera[1] - target[i].x(), ey = camera[0] * X[1] + camera[2] - target[i].y();
      const T robust = T(std::sqrt(weight[i]) * sigma) / sqrt(ex * ex + ey * ey + T(sigma * sigma));
      residual[2 * i] = robust * ex, residual[2 * i + 1] = robust * ey;
    }
    return true;
  }
};

// F_world: sum_k c_k rho_3d(|(X_k - X_midhip) - W_k|) over the BODY_25
// points, W_k the detector's 3D points relative to its mid-hip, rho
// Geman-McClure with a scale in metres.
struct WorldCost {
  const BodyFitter::Rig& rig;
  std::array<Vec3, 25> target{};
  std::array<double, 25> weight{};
  double sigma = 0.1;
  std::array<bool, kJoints> need{};

  template <class T>
  bool operator()(const T* global, const T* body, const T* jaw, const T* betas, T* residual) const {
    const T zero[45] = {};
    const Posed<T> p = pose_rig(rig, global, body, zero, zero, jaw, betas, need);
    const V3<T> hip = point(rig, p, 8, betas);
    for (int k = 0; k < 25; ++k) {
      const V3<T> e = point(rig, p, k, betas) - hip - target[k].cast<T>();
      const T robust = T(std::sqrt(weight[k]) * sigma) / sqrt(e.squaredNorm() + T(sigma * sigma));
      for (int c = 0; c < 3; ++c) residual[3 * k + c] = weight[k] > 0 ? robust * e[c] : T(0);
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
  std::array<bool, kJoints> need;

  template <class T>
  bool operator()(const T* global, const T* body, const T* hand, const T* betas, T* residual) const {
    const T zero[45] = {};
    const Posed<T> p = side == 0 ? pose_rig(rig, global, body, hand, zero, zero, betas, need)
                                 : pose_rig(rig, global, body, zero, hand, zero, betas, need);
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
    std::array<bool, kJoints> need{};
    for (int j = 0; j < 22; ++j) need[j] = true;
    const Posed<T> p = pose_rig(rig, global, body, zero, zero, zero, betas, need);
    for (int j = 0; j < 22; ++j)
      for (int c = 0; c < 3; ++c) residual[j * 3 + c] = T(std::sqrt(weight)) * (p.t[j][c] - T(target[j][c]));
    return true;
  }
};

// weight_i (x_i - x0_i): shape toward zero, poses toward where they started.
template <int N>
struct DeviationCost {
  Eigen::Matrix<double, N, 1> start;
  Eigen::Matrix<double, N, 1> weight;
  DeviationCost(const Eigen::Matrix<double, N, 1>& x0, double w) : start(x0), weight(Eigen::Matrix<double, N, 1>::Constant(w)) {}
  DeviationCost(const Eigen::Matrix<double, N, 1>& x0, const Eigen::Matrix<double, N, 1>& w) : start(x0), weight(w) {}
  template <class T>
  bool operator()(const T* x, T* residual) const {
    for (int i = 0; i < N; ++i) residual[i] = T(std::sqrt(weight[i])) * (x[i] - T(start[i]));
    return true;
  }
};

// The body pose prior per joint: the spine, collars and wrists, which 2D
// keypoints barely see, are held three times as firmly as the limbs.
Eigen::Matrix<double, 63, 1> body_pose_weights(double w) {
  Eigen::Matrix<double, 63, 1> weights = Eigen::Matrix<double, 63, 1>::Constant(w);
  for (int joint : {3, 6, 9, 13, 14, 20, 21}) weights.segment<3>((joint - 1) * 3).setConstant(3 * w);
  return weights;
}

// Elbows and knees are hinges that bend one way: SMPLify's angle prior as a
// one-sided penalty on the bending component (left elbow y, right elbow y,
// left knee x, right knee x of the body pose), plus a penalty on the two
// other components, about which these joints hardly turn.
struct HingeCost {
  double bend_weight, off_axis_weight;
  template <class T>
  bool operator()(const T* body, T* residual) const {
    constexpr int joint[4] = {18, 19, 4, 5};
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
      p.vertex = r.add_vertex(m, smplx::kExtraJointVertices[row - kJoints]);
    } else {
      const int l = row - kJoints - int(smplx::kExtraJointVertices.size());
      std::vector<int> corners;
      std::vector<double> bary;
      for (int i = 0; i < 3; ++i) corners.push_back(m.faces(m.landmark_faces[l], i)), bary.push_back(m.landmark_bary(l, i));
      p.vertex = r.add_point(m, corners, bary);
    }
  }
  for (int side = 0; side < 2; ++side) {
    const smplx::HandPart hand = smplx::hand_part(m, side == 0 ? smplx::Side::left : smplx::Side::right);
    for (int i = 0; i < kHandSamples; ++i) r.hand_samples[side][i] = r.add_vertex(m, hand.vertices[i * kHandSampleStep]);
  }
}

BodyFitter::~BodyFitter() = default;

namespace {

Parameters parameters_of(const CopyPasteResult& c) {
  Parameters x;
  for (int i = 0; i < 3; ++i) x.global[i] = c.global_orient[i];
  for (int i = 0; i < 63; ++i) x.body[i] = c.body_pose[i];
  for (int i = 0; i < 45; ++i) x.left[i] = c.left_hand_pose[i], x.right[i] = c.right_hand_pose[i];
  for (int i = 0; i < kBetas; ++i) x.betas[i] = c.betas[i];
  for (int i = 0; i < 3; ++i) x.jaw[i] = c.jaw_pose[i];
  return x;
}

Parameters start_parameters(const FitInput& in) {
  if (in.regressed) return parameters_of(*in.regressed);
  Parameters x;
  x.global = {M_PI, 0, 0};  // upright, facing the camera: model y up is image y down
  return x;
}

Posed<double> pose_of(const BodyFitter::Rig& rig, const Parameters& x) {
  return pose_rig(rig, x.global.data(), x.body.data(), x.left.data(), x.right.data(), x.jaw.data(), x.betas.data());
}

CopyPasteResult to_result(const Parameters& x) {
  CopyPasteResult c{};
  for (int i = 0; i < 3; ++i) c.global_orient[i] = float(x.global[i]);
  for (int i = 0; i < 63; ++i) c.body_pose[i] = float(x.body[i]);
  for (int i = 0; i < 45; ++i) c.left_hand_pose[i] = float(x.left[i]), c.right_hand_pose[i] = float(x.right[i]);
  for (int i = 0; i < kBetas; ++i) c.betas[i] = float(x.betas[i]);
  for (int i = 0; i < 3; ++i) c.jaw_pose[i] = float(x.jaw[i]);
  c.body_pose_72.setZero();
  c.body_pose_72.head(3) = c.global_orient;
  c.body_pose_72.segment(3, 63) = c.body_pose;
  c.right_wrist_local = c.left_wrist_local = Eigen::Matrix3f::Identity();
  return c;
}

Eigen::Matrix<double, Eigen::Dynamic, 3> model_points(const BodyFitter::Rig& rig, const Parameters& x) {
  const Posed<double> p = pose_of(rig, x);
  Eigen::Matrix<double, Eigen::Dynamic, 3> out(kPoints, 3);
  for (int k = 0; k < kPoints; ++k) out.row(k) = point(rig, p, k, x.betas.data()).transpose();
  return out;
}

// image = s * (x, y) + t
Eigen::Matrix<double, Eigen::Dynamic, 2> project_points(const BodyFitter::Rig& rig, const Parameters& x,
                                                         const std::array<double, 3>& camera) {
  const Eigen::Matrix<double, Eigen::Dynamic, 2> xy = model_points(rig, x).leftCols(2);
  return (camera[0] * xy).rowwise() + Eigen::RowVector2d(camera[1], camera[2]);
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
  return project_points(*rig_, parameters_of(c), {camera[0], camera[1], camera[2]});
}

Eigen::Matrix<double, Eigen::Dynamic, 3> BodyFitter::points_3d(const CopyPasteResult& c) const {
  return model_points(*rig_, parameters_of(c));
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

  // Keypoint groups: body 0..24, left hand 25..45, right hand 46..66, face 67..117 (model points).
  struct Group {
    int first, count, side;
  };
  const Group groups[4] = {{0, 25, -1}, {25, 21, 0}, {46, 21, 1}, {67, 51, -1}};
  auto keypoint_cost = [&]<int N>(const Group& g) -> ceres::CostFunction* {
    auto* cost = new KeypointCost<N>{rig, g.first, g.side};
    cost->sigma = w.sigma_px;
    std::vector<int> ids;
    for (int i = 0; i < N; ++i) {
      const int k = g.first + i;
      ids.push_back(k);
      const Keypoint& t = kp[keypoint_index(k)];
      cost->target[i] = {t.x, t.y};
      const double group = k >= 67 ? w.face : 1.0;
      cost->weight[i] = t.confidence > 0.05f ? w.keypoints * group * t.confidence : 0;
    }
    cost->need = rig.joints_for(ids, {});
    if (g.side < 0) return new ceres::AutoDiffCostFunction<KeypointCost<N>, 2 * N, 3, 63, 3, kBetas, 3>(cost);
    return new ceres::AutoDiffCostFunction<KeypointCost<N>, 2 * N, 3, 63, 45, kBetas, 3>(cost);
  };
  auto add_world = [&](ceres::Problem& problem) {
    if (in.world.size() < 25 || w.world <= 0) return;
    auto* cost = new WorldCost{rig};
    cost->sigma = w.world_sigma_m;
    std::vector<int> ids;
    for (int k = 0; k < 25; ++k) {
      ids.push_back(k);
      cost->target[k] = in.world[k].cast<double>();
      cost->weight[k] = kp[k].confidence > 0.3f ? w.world * kp[k].confidence : 0;
    }
    cost->need = rig.joints_for(ids, {});
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<WorldCost, 75, 3, 63, 3, kBetas>(cost), nullptr,
                             x.global.data(), x.body.data(), x.jaw.data(), x.betas.data());
  };
  auto add_priors = [&](ceres::Problem& problem) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<DeviationCost<kBetas>, kBetas, kBetas>(
                                 new DeviationCost<kBetas>(Eigen::Matrix<double, kBetas, 1>::Zero(), w.shape)),
                             nullptr, x.betas.data());
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<DeviationCost<63>, 63, 63>(
                                 new DeviationCost<63>(Eigen::Map<const Eigen::Matrix<double, 63, 1>>(x0.body.data()), body_pose_weights(w.pose))),
                             nullptr, x.body.data());
    for (auto [hand, hand0] : {std::pair{x.left.data(), x0.left.data()}, std::pair{x.right.data(), x0.right.data()}})
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<DeviationCost<45>, 45, 45>(
                                   new DeviationCost<45>(Eigen::Map<const Eigen::Matrix<double, 45, 1>>(hand0), w.hand_pose)),
                               nullptr, hand);
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<DeviationCost<3>, 3, 3>(
                                 new DeviationCost<3>(Eigen::Vector3d::Zero(), w.pose)),
                             nullptr, x.jaw.data());
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<HingeCost, 12, 63>(new HingeCost{w.bend_limit, w.hinge}),
                             nullptr, x.body.data());
  };
  auto add_keypoints = [&](ceres::Problem& problem, bool body_only = false) {
    for (const Group& g : groups) {
      if (body_only && &g != &groups[0]) continue;
      // A group with no detected keypoint adds nothing but work.
      bool any = false;
      for (int i = 0; i < g.count; ++i) any |= kp[keypoint_index(g.first + i)].confidence > 0.05f;
      if (!any) continue;
      double* third = g.side == 0 ? x.left.data() : g.side == 1 ? x.right.data() : x.jaw.data();
      ceres::CostFunction* cost = g.count == 25   ? keypoint_cost.template operator()<25>(g)
                                  : g.count == 21 ? keypoint_cost.template operator()<21>(g)
                                                  : keypoint_cost.template operator()<51>(g);
      problem.AddResidualBlock(cost, nullptr, x.global.data(), x.body.data(), third, x.betas.data(), x.camera.data());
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

  // Stage 0 (no regression to start from): camera and global orientation on the body keypoints alone.
  if (!in.regressed) {
    ceres::Problem problem;
    add_keypoints(problem, true);
    for (double* block : {x.body.data(), x.left.data(), x.right.data(), x.jaw.data(), x.betas.data()})
      if (problem.HasParameterBlock(block)) problem.SetParameterBlockConstant(block);
    solve(problem, 10);
  }
  // Stage 1: F_2d + F_pri; the body first (hands held), then everything, so
  // that the hands' keypoints do not twist an arm that is not in place yet.
  {
    ceres::Problem problem;
    add_keypoints(problem, true);
    add_priors(problem);
    add_world(problem);
    for (double* block : {x.left.data(), x.right.data()}) problem.SetParameterBlockConstant(block);
    solve(problem, o.stage1_iterations / 2);
  }
  {
    ceres::Problem problem;
    add_keypoints(problem);
    add_priors(problem);
    add_world(problem);
    solve(problem, o.stage1_iterations - o.stage1_iterations / 2);
  }
  result.stage1_error_px = mean_error(rig, x, kp);
  // Stage 2: + F_mesh (hands the hand module saw) + F_3d.
  {
    ceres::Problem problem;
    add_keypoints(problem);
    add_priors(problem);
    add_world(problem);
    const Posed<double> p1 = pose_of(rig, x);  // stage 1's result
    auto* joints = new Joints3dCost{rig, {}, w.joints_3d};
    for (int j = 0; j < 22; ++j) joints->target[j] = p1.t[j];
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Joints3dCost, 66, 3, 63, kBetas>(joints), nullptr,
                             x.global.data(), x.body.data(), x.betas.data());
    if (in.regressed) {
      // The hand module's mesh: the regressed pose's hands around their wrists.
      const Posed<double> pr = pose_of(rig, x0);
      for (int side = 0; side < 2; ++side) {
        if (!(side == 0 ? in.left_hand_regressed : in.right_hand_regressed)) continue;
        auto* mesh = new HandMeshCost{rig, side, {}, w.mesh, {}};
        mesh->need = rig.joints_for({}, std::vector<int>(rig.hand_samples[side].begin(), rig.hand_samples[side].end()));
        mesh->need[side == 0 ? kLeftWrist : kRightWrist] = true;
        for (int i = 0; i < kHandSamples; ++i)
          mesh->target[i] = skin_vertex(rig, pr, rig.hand_samples[side][i], x0.betas.data()) - pr.t[side == 0 ? kLeftWrist : kRightWrist];
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<HandMeshCost, 3 * kHandSamples, 3, 63, 45, kBetas>(mesh),
                                 nullptr, x.global.data(), x.body.data(), side == 0 ? x.left.data() : x.right.data(),
                                 x.betas.data());
      }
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
