#pragma once
// The face fit's data term as a Ceres functor with Create(): OpenPose's face
// points against the model's face landmarks (face_points.hpp), posed through
// the body's chain with the head's local rotation, the jaw and the
// expression free, projected by a weak-perspective camera (image = s X_xy +
// t). Parameter blocks, in this order: head rotation (3, joint 15's local
// axis-angle), jaw (3), expression (fit::kExpressions), camera (s, tx, ty).
// The rest of the body (pose, betas) is fixed: the stage runs after
// integration.
#include <ceres/ceres.h>

#include <cmath>
#include <vector>

#include "host/face/face_points.hpp"
#include "host/fit/rig.hpp"

namespace vkm::host::face {

// A landmark posed as the smplx package does: each corner blended (shape,
// expression, pose correctives), skinned, then combined barycentrically.
// `offsets` are the constant correctives per corner, `features` the head's
// and the jaw's (R - I).
template <class T>
fit::V3<T> posed_landmark(const FacePoints& face, const fit::Posed<T>& posed, const FaceLandmark& l, const T* betas,
                          const T* expression, const std::vector<Eigen::Vector3d>& offsets, const T* features) {
  fit::V3<T> out = fit::V3<T>::Zero();
  for (int i = 0; i < 3; ++i) {
    const FaceCorner& c = face.corners()[std::size_t(l.corners[i])];
    const Eigen::Vector3d& offset = offsets[std::size_t(l.corners[i])];
    fit::V3<T> v;
    for (int r = 0; r < 3; ++r) {
      T s = T(c.rest[r] + offset[r]);
      for (int b = 0; b < fit::kBetas; ++b) s += T(c.shape_dirs(r, b)) * betas[b];
      for (int e = 0; e < fit::kExpressions; ++e) s += T(c.expression_dirs(r, e)) * expression[e];
      for (int f = 0; f < kFreeFeatures; ++f) s += T(c.free_correctives(r, f)) * features[f];
      v[r] = s;
    }
    fit::V3<T> skinned = fit::V3<T>::Zero();
    for (const auto& [j, w] : c.weights) skinned += T(w) * (posed.R[j] * (v - posed.rest[j]) + posed.t[j]);
    out += T(l.bary[i]) * skinned;
  }
  return out;
}

// The head's and the jaw's (R - I), row-major, from their axis-angles.
template <class T>
void free_features(const T* head, const T* jaw, T* features) {
  const fit::M3<T> H = fit::rotation(head), J = fit::rotation(jaw);
  for (int e = 0; e < 9; ++e) {
    features[e] = H(e / 3, e % 3) - T(e / 3 == e % 3 ? 1 : 0);
    features[9 + e] = J(e / 3, e % 3) - T(e / 3 == e % 3 ? 1 : 0);
  }
}

struct FacePointCost {
  struct Point {
    const FaceLandmark* landmark;
    Eigen::Vector2d target;  // image pixels
    double weight;           // confidence / sigma^2
  };
  static constexpr int kMaxPoints = kFacePoints;
  const FacePoints& face;
  std::vector<Point> points;
  std::vector<Eigen::Vector3d> offsets;
  std::array<double, 3> global{};
  std::array<double, 63> body{};
  std::array<double, fit::kBetas> betas{};
  double robust_px = 3;  // Geman-McClure scale: a point this far off counts half
  std::array<bool, fit::kJoints> need{};

  // At most kMaxPoints points (unused residuals are zero).
  static ceres::CostFunction* Create(const FacePoints& face, std::vector<Point> points, std::vector<Eigen::Vector3d> offsets,
                                     const double* global, const double* body_pose, const double* betas, double robust_px) {
    auto* cost = new FacePointCost{face, std::move(points), std::move(offsets)};
    std::copy(global, global + 3, cost->global.begin());
    std::copy(body_pose, body_pose + 63, cost->body.begin());
    std::copy(betas, betas + fit::kBetas, cost->betas.begin());
    cost->robust_px = robust_px;
    const fit::Rig& rig = face.rig();
    for (const Point& p : cost->points)
      for (int corner : p.landmark->corners)
        for (const auto& [j, w] : face.corners()[std::size_t(corner)].weights)
          for (int a = j; a >= 0 && !cost->need[a]; a = rig.parents[a]) cost->need[a] = true;
    return new ceres::AutoDiffCostFunction<FacePointCost, 2 * kMaxPoints, 3, 3, fit::kExpressions, 3>(cost);
  }

  template <class T>
  bool operator()(const T* head, const T* jaw, const T* expression, const T* camera, T* residual) const {
    T g[3], b[63], beta[fit::kBetas], features[kFreeFeatures];
    const T zero[45] = {};
    for (int i = 0; i < 3; ++i) g[i] = T(global[i]);
    for (int i = 0; i < 63; ++i) b[i] = T(body[i]);
    for (int i = 0; i < 3; ++i) b[(smplx::kHead - 1) * 3 + i] = head[i];
    for (int i = 0; i < fit::kBetas; ++i) beta[i] = T(betas[i]);
    free_features(head, jaw, features);
    const fit::Posed<T> posed = fit::pose_rig(face.rig(), g, b, zero, zero, jaw, beta, need, expression);
    for (int i = 0; i < 2 * kMaxPoints; ++i) residual[i] = T(0);
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Point& p = points[i];
      const fit::V3<T> X = posed_landmark(face, posed, *p.landmark, beta, expression, offsets, features);
      const T ex = camera[0] * X[0] + camera[1] - p.target.x(), ey = camera[0] * X[1] + camera[2] - p.target.y();
      const T robust = T(std::sqrt(p.weight) * robust_px) / sqrt(ex * ex + ey * ey + T(robust_px * robust_px));
      residual[2 * i] = robust * ex, residual[2 * i + 1] = robust * ey;
    }
    return true;
  }
};

}  // namespace vkm::host::face
