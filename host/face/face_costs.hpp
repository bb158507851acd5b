#pragma once
// The face fit's data term as a Ceres functor with Create(): face points
// (OpenPose's 68 or MediaPipe's 468 face-mesh points) against the model's
// landmarks for them (face_points.hpp), posed through
// the body's chain with the head's local rotation, the jaw and the
// expression free, projected by a weak-perspective camera (image = s X_xy +
// t). Parameter blocks, in this order: head rotation (3, joint 15's local
// axis-angle), jaw (3), expression (fit::kExpressions). The rest of the
// body (pose, betas) and the camera (s, tx, ty) are fixed: the stage runs
// after integration.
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
  const FacePoints& face;
  std::vector<Point> points;
  std::array<double, 3> global{};
  std::array<double, 63> body{};
  std::array<double, fit::kBetas> betas{};
  std::array<double, 3> camera{};  // s, tx, ty
  double robust_px = 3;  // Geman-McClure scale: a point this far off counts half
  std::array<bool, fit::kJoints> need{};
  // The corners the points use, each posed once per evaluation (the 468
  // mesh points share most of theirs), with what stays constant during the
  // fit folded into `base`: the template, the shape blend (betas are fixed)
  // and the other joints' pose correctives.
  std::vector<int> corners;            // into face.corners()
  std::vector<Eigen::Vector3d> base;   // per used corner
  std::vector<std::array<int, 3>> point_corners;  // per point, into `corners`

  // Two residuals per point (the 68 OpenPose points or the 468 mesh points).
  static ceres::CostFunction* Create(const FacePoints& face, std::vector<Point> points, const std::vector<Eigen::Vector3d>& offsets,
                                     const double* global, const double* body_pose, const double* betas, const double* camera,
                                     double robust_px) {
    auto* cost = new FacePointCost{face, std::move(points)};
    std::copy(global, global + 3, cost->global.begin());
    std::copy(body_pose, body_pose + 63, cost->body.begin());
    std::copy(betas, betas + fit::kBetas, cost->betas.begin());
    std::copy(camera, camera + 3, cost->camera.begin());
    cost->robust_px = robust_px;
    const fit::Rig& rig = face.rig();
    std::vector<int> local(face.corners().size(), -1);
    for (const Point& p : cost->points) {
      std::array<int, 3> mine{};
      for (int i = 0; i < 3; ++i) {
        const int corner = p.landmark->corners[std::size_t(i)];
        if (local[std::size_t(corner)] < 0) {
          local[std::size_t(corner)] = int(cost->corners.size());
          cost->corners.push_back(corner);
          const FaceCorner& c = face.corners()[std::size_t(corner)];
          Eigen::Vector3d v = c.rest + offsets[std::size_t(corner)];
          for (int b = 0; b < fit::kBetas; ++b) v += c.shape_dirs.col(b) * betas[b];
          cost->base.push_back(v);
          for (const auto& [j, w] : c.weights)
            for (int a = j; a >= 0 && !cost->need[a]; a = rig.parents[a]) cost->need[a] = true;
        }
        mine[std::size_t(i)] = local[std::size_t(corner)];
      }
      cost->point_corners.push_back(mine);
    }
    const int residuals = 2 * int(cost->points.size());
    return new ceres::AutoDiffCostFunction<FacePointCost, ceres::DYNAMIC, 3, 3, fit::kExpressions>(cost, residuals);
  }

  template <class T>
  bool operator()(const T* head, const T* jaw, const T* expression, T* residual) const {
    T g[3], b[63], beta[fit::kBetas], features[kFreeFeatures];
    const T zero[45] = {};
    for (int i = 0; i < 3; ++i) g[i] = T(global[i]);
    for (int i = 0; i < 63; ++i) b[i] = T(body[i]);
    for (int i = 0; i < 3; ++i) b[(smplx::kHead - 1) * 3 + i] = head[i];
    for (int i = 0; i < fit::kBetas; ++i) beta[i] = T(betas[i]);
    free_features(head, jaw, features);
    const fit::Posed<T> posed = fit::pose_rig(face.rig(), g, b, zero, zero, jaw, beta, need, expression);
    // posed_landmark's steps, one corner at a time.
    std::vector<fit::V3<T>> at(corners.size());
    for (std::size_t k = 0; k < corners.size(); ++k) {
      const FaceCorner& c = face.corners()[std::size_t(corners[k])];
      fit::V3<T> v;
      for (int r = 0; r < 3; ++r) {
        T s = T(base[k][r]);
        for (int e = 0; e < fit::kExpressions; ++e) s += expression[e] * c.expression_dirs(r, e);
        for (int f = 0; f < kFreeFeatures; ++f) s += features[f] * c.free_correctives(r, f);
        v[r] = s;
      }
      fit::V3<T> skinned = fit::V3<T>::Zero();
      for (const auto& [j, w] : c.weights) skinned += (posed.R[j] * (v - posed.rest[j]) + posed.t[j]) * w;
      at[k] = skinned;
    }
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Point& p = points[i];
      const fit::V3<T> X = at[std::size_t(point_corners[i][0])] * p.landmark->bary[0] +
                           at[std::size_t(point_corners[i][1])] * p.landmark->bary[1] +
                           at[std::size_t(point_corners[i][2])] * p.landmark->bary[2];
      const T ex = X[0] * camera[0] + (camera[1] - p.target.x()), ey = X[1] * camera[0] + (camera[2] - p.target.y());
      const T robust = T(std::sqrt(p.weight) * robust_px) / sqrt(ex * ex + ey * ey + T(robust_px * robust_px));
      residual[2 * i] = robust * ex, residual[2 * i + 1] = robust * ey;
    }
    return true;
  }
};

}  // namespace vkm::host::face
