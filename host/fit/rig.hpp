#pragma once
// The SMPL-X model reduced to what the optimiser's costs read, and its
// kinematics templated on the scalar (double, or Ceres' Jet for automatic
// derivatives): rest joints as a linear function of beta, the few vertices
// behind the keypoints and the hand samples with their shape directions and
// (at most four) skinning weights; pose_rig() walks the kinematic chain as the
// smplx package's batch_rigid_transform does, skin_vertex() is linear blend
// skinning of one vertex. Pose correctives are left out (they move these
// vertices by millimetres; the final skinning applies them).
#include <ceres/rotation.h>

#include <Eigen/Dense>

#include <array>
#include <vector>

#include "smplx/model.hpp"
#include "smplx/parts.hpp"

namespace vkm::host::fit {

constexpr int kJoints = smplx::kJoints, kBetas = 10, kExpressions = 10;
constexpr int kPoints = 118;  // OpenPose order without the 17 face-contour points
constexpr int kHandSampleStep = 8;
constexpr int kHandSamples = (smplx::kHandVertices + kHandSampleStep - 1) / kHandSampleStep;  // 98

using Vec3 = Eigen::Vector3d;

// The model reduced to what the costs read: rest joints as a linear function
// of beta, and the few vertices the keypoints and hand samples use, each with
// its shape directions and (at most four) skinning weights.
struct Rig {
  // Builds the rig of a model: its joints, the vertices behind the 118 keypoints and the hand samples.
  explicit Rig(const smplx::Model& model);

  std::array<int, kJoints> parents{};
  Eigen::Matrix<double, kJoints * 3, 1> joints0;
  Eigen::Matrix<double, kJoints * 3, kBetas> joint_dirs;
  // The expression moves the joints too (the smplx package regresses them
  // from the mesh with shape and expression blended in).
  Eigen::Matrix<double, kJoints * 3, kExpressions> joint_expression_dirs;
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
    Eigen::Matrix<double, 3, kExpressions> expression_dirs;  // zero where the model has fewer expressions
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
  int add_point(const smplx::Model& m, const std::vector<int>& corners, const std::vector<double>& bary);
  int add_vertex(const smplx::Model& m, int v) { return add_point(m, {v}, {1.0}); }

  // The joints a set of points reads, with their ancestors (what pose_rig must compute).
  std::array<bool, kJoints> joints_for(const std::vector<int>& point_ids, const std::vector<int>& vertex_ids) const;
};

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

// `expression` (kExpressions values) may be null: the neutral face.
template <class T>
Posed<T> pose_rig(const Rig& rig, const T* global, const T* body, const T* left, const T* right,
                  const T* jaw, const T* betas, const std::array<bool, kJoints>& need = all_joints(),
                  const T* expression = nullptr) {
  Posed<T> p;
  for (int j = 0; j < kJoints; ++j) {
    if (!need[j]) continue;
    V3<T> r;
    for (int c = 0; c < 3; ++c) {
      T v = T(rig.joints0[j * 3 + c]);
      for (int b = 0; b < kBetas; ++b) v += T(rig.joint_dirs(j * 3 + c, b)) * betas[b];
      if (expression)
        for (int e = 0; e < kExpressions; ++e) v += T(rig.joint_expression_dirs(j * 3 + c, e)) * expression[e];
      r[c] = v;
    }
    p.rest[j] = r;
  }
  for (int j = 0; j < kJoints; ++j) {
    if (!need[j]) continue;
    T aa[3] = {T(0), T(0), T(0)};
    for (int c = 0; c < 3; ++c) {
      if (j == smplx::kPelvis) aa[c] = global[c];
      else if (j <= smplx::kRightWrist) aa[c] = body[(j - 1) * 3 + c];
      else if (j == smplx::kJaw) aa[c] = jaw[c];
      else if (j >= smplx::kLeftHandFirst && j < smplx::kRightHandFirst)
        aa[c] = left[(j - smplx::kLeftHandFirst) * 3 + c] + T(rig.hand_mean_left[(j - smplx::kLeftHandFirst) * 3 + c]);
      else if (j >= smplx::kRightHandFirst)
        aa[c] = right[(j - smplx::kRightHandFirst) * 3 + c] + T(rig.hand_mean_right[(j - smplx::kRightHandFirst) * 3 + c]);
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

// `expression` (kExpressions values) may be null: the neutral face.
template <class T>
V3<T> skin_vertex(const Rig& rig, const Posed<T>& p, int v, const T* betas, const T* expression = nullptr) {
  V3<T> out = V3<T>::Zero();
  for (const Rig::Entry& e : rig.vertices[v].entries) {
    V3<T> weighted;
    for (int c = 0; c < 3; ++c) {
      T s = T(e.rest[c]);
      for (int b = 0; b < kBetas; ++b) s += T(e.dirs(c, b)) * betas[b];
      if (expression)
        for (int x = 0; x < kExpressions; ++x) s += T(e.expression_dirs(c, x)) * expression[x];
      weighted[c] = s - T(e.w) * p.rest[e.joint][c];
    }
    out += p.R[e.joint] * weighted + T(e.w) * p.t[e.joint];
  }
  return out;
}

// `expression` may be null: the neutral face (`p` posed with the same expression).
template <class T>
V3<T> point(const Rig& rig, const Posed<T>& p, int k, const T* betas, const T* expression = nullptr) {
  const Rig::Point& pt = rig.points[k];
  return pt.joint >= 0 ? p.t[pt.joint] : skin_vertex(rig, p, pt.vertex, betas, expression);
}

}  // namespace vkm::host::fit
