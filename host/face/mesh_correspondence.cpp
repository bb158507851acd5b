#include "host/face/mesh_correspondence.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <numeric>
#include <stdexcept>

#include "host/detect/face_mesh_ibug.hpp"
#include "smplx/parts.hpp"

namespace vkm::host::face {
namespace {

Eigen::Vector3d vertex(const smplx::Model& m, int v) { return m.v_template.row(v).transpose(); }

Eigen::Vector3d on_face(const smplx::Model& m, int f, const Eigen::Vector3d& bary) {
  return bary[0] * vertex(m, m.faces(f, 0)) + bary[1] * vertex(m, m.faces(f, 1)) + bary[2] * vertex(m, m.faces(f, 2));
}

// The closest point of triangle (a, b, c) to p, as barycentric weights
// (Ericson, Real-Time Collision Detection, 5.1.5: the Voronoi regions of
// the vertices, then the edges, then the inside).
Eigen::Vector3d closest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                    const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return {1, 0, 0};
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return {0, 1, 0};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return {1 - v, v, 0};
  }
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return {0, 0, 1};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return {1 - w, 0, w};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {0, 1 - w, w};
  }
  const double denom = 1 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  return {1 - v - w, v, w};
}

// The head surface: faces whose corners are each skinned at least half to
// the head and the jaw, and of those the largest piece joined by shared
// vertices (eyeballs, skinned to the eye joints, are not part of it either way).
std::vector<int> head_faces(const smplx::Model& m) {
  std::vector<double> head(std::size_t(m.num_vertices), 0.0);
  for (int v = 0; v < m.num_vertices; ++v)
    for (smplx::Model::Sparse::InnerIterator it(m.weights, v); it; ++it)
      if (it.col() == smplx::kHead || it.col() == smplx::kJaw) head[std::size_t(v)] += it.value();
  std::vector<int> candidates;
  for (int f = 0; f < m.faces.rows(); ++f)
    if (head[std::size_t(m.faces(f, 0))] >= 0.5 && head[std::size_t(m.faces(f, 1))] >= 0.5 && head[std::size_t(m.faces(f, 2))] >= 0.5)
      candidates.push_back(f);
  // Pieces by union-find over the candidates' vertices.
  std::vector<int> parent(std::size_t(m.num_vertices));
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int v) {
    while (parent[std::size_t(v)] != v) v = parent[std::size_t(v)] = parent[std::size_t(parent[std::size_t(v)])];
    return v;
  };
  for (int f : candidates)
    for (int k = 1; k < 3; ++k) parent[std::size_t(find(m.faces(f, k)))] = find(m.faces(f, 0));
  std::vector<int> size(std::size_t(m.num_vertices), 0);
  for (int f : candidates) ++size[std::size_t(find(m.faces(f, 0)))];
  const int biggest = int(std::max_element(size.begin(), size.end()) - size.begin());
  std::vector<int> out;
  for (int f : candidates)
    if (find(m.faces(f, 0)) == biggest) out.push_back(f);
  return out;
}

// Thin-plate spline in 3D (kernel |r|, with an affine part) through the
// anchors' displacements, smoothed by `lambda` (metres): d(x) = sum_k w_k |x - c_k| + A [1 x].
struct ThinPlate {
  Eigen::Matrix3Xd centres;
  Eigen::MatrixX3d weights;  // N + 4 rows: kernel weights, then the affine part
  Eigen::Vector3d operator()(const Eigen::Vector3d& x) const {
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    const Eigen::Index n = centres.cols();
    for (Eigen::Index k = 0; k < n; ++k) d += (x - centres.col(k)).norm() * weights.row(k).transpose();
    d += weights.row(n).transpose();
    for (int a = 0; a < 3; ++a) d += x[a] * weights.row(n + 1 + a).transpose();
    return d;
  }
};

ThinPlate fit_thin_plate(const Eigen::Matrix3Xd& centres, const Eigen::Matrix3Xd& displacement, double lambda) {
  const Eigen::Index n = centres.cols();
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n + 4, n + 4);
  Eigen::MatrixX3d b = Eigen::MatrixX3d::Zero(n + 4, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) A(i, j) = (centres.col(i) - centres.col(j)).norm();
    A(i, i) += lambda;
    A(i, n) = A(n, i) = 1;
    for (int a = 0; a < 3; ++a) A(i, n + 1 + a) = A(n + 1 + a, i) = centres(a, i);
    b.row(i) = displacement.col(i).transpose();
  }
  return {centres, A.fullPivLu().solve(b)};
}

}  // namespace

Eigen::Vector3d rest_position(const smplx::Model& m, const MeshPointOnModel& p) { return on_face(m, p.face, p.bary); }

FaceMeshCorrespondence register_face_mesh(const smplx::Model& m, const formats::CanonicalFaceMesh& mesh) {
  if (int(m.landmark_faces.size()) != smplx::kStaticLandmarks)
    throw std::invalid_argument("the body model has no 51 face landmarks (lmk_faces_idx): the face mesh cannot be placed");
  if (int(mesh.vertices.size()) != formats::kFaceMeshPoints) throw std::invalid_argument("not a 468-point canonical face mesh");
  // 1. Anchors: iBUG points 17..67 are the static landmarks, 0..16 the frontal contour row (row 0).
  std::vector<Eigen::Vector3d> model_anchor, mesh_anchor;
  for (int k = 0; k < 68; ++k) {
    int face;
    Eigen::Vector3d bary;
    if (k >= 17) {
      face = m.landmark_faces[std::size_t(k - 17)];
      bary = m.landmark_bary.row(k - 17).transpose();
    } else if (m.has_contour()) {
      face = m.contour_faces[std::size_t(k)];
      bary = m.contour_bary.row(k).transpose();
    } else {
      continue;
    }
    model_anchor.push_back(on_face(m, face, bary));
    mesh_anchor.push_back(mesh.vertices[std::size_t(detect::kFaceMeshToIbug68[k])]);
  }
  const Eigen::Index n = Eigen::Index(model_anchor.size());
  Eigen::Matrix3Xd src(3, n), dst(3, n);
  for (Eigen::Index i = 0; i < n; ++i) src.col(i) = mesh_anchor[std::size_t(i)], dst.col(i) = model_anchor[std::size_t(i)];
  // 2. Similarity, then the warp of what it leaves.
  const Eigen::Matrix4d T = Eigen::umeyama(src, dst, true);
  auto similar = [&](const Eigen::Vector3d& x) { return Eigen::Vector3d(T.topLeftCorner<3, 3>() * x + T.topRightCorner<3, 1>()); };
  FaceMeshCorrespondence out;
  out.scale = std::cbrt(T.topLeftCorner<3, 3>().determinant());
  Eigen::Matrix3Xd moved(3, n), residual(3, n);
  double sq = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    moved.col(i) = similar(src.col(i));
    residual.col(i) = dst.col(i) - moved.col(i);
    sq += residual.col(i).squaredNorm();
  }
  out.anchor_rms_m = std::sqrt(sq / double(n));
  // Smoothing of a few millimetres: the anchors are interpolated closely
  // without folding the mesh between them where two landmark layouts disagree.
  const ThinPlate warp = fit_thin_plate(moved, residual, 0.002);
  // 3. Embedding in the head surface.
  const std::vector<int> faces = head_faces(m);
  if (faces.empty()) throw std::invalid_argument("the body model has no head faces (none skinned mostly to the head and jaw)");
  out.head_faces = int(faces.size());
  // The warp moves a point at most a quarter of the face's height (about 4
  // cm on a real face): far more means the model's landmarks are not a face
  // (a random test model), and the similarity alone is the better guess.
  const double limit = 0.25 * 17.7 * out.scale;
  for (const Eigen::Vector3d& c : mesh.vertices) {
    const Eigen::Vector3d x0 = similar(c);
    Eigen::Vector3d d = warp(x0);
    if (d.norm() > limit) d *= limit / d.norm();
    const Eigen::Vector3d x = x0 + d;
    MeshPointOnModel best;
    double best_d = 1e30;
    for (int f : faces) {
      const Eigen::Vector3d a = vertex(m, m.faces(f, 0)), b = vertex(m, m.faces(f, 1)), cc = vertex(m, m.faces(f, 2));
      // A cheap reject before the exact distance: the triangle's bounding sphere.
      const Eigen::Vector3d centre = (a + b + cc) / 3;
      const double radius = std::max({(a - centre).norm(), (b - centre).norm(), (cc - centre).norm()});
      const double lower = (x - centre).norm() - radius;
      if (lower > 0 && lower * lower >= best_d) continue;
      const Eigen::Vector3d w = closest_on_triangle(x, a, b, cc);
      const double d = (w[0] * a + w[1] * b + w[2] * cc - x).squaredNorm();
      if (d < best_d) best_d = d, best = {f, w, 0};
    }
    if (!(best_d < 1e30))
      throw std::invalid_argument("the face mesh's point " + std::to_string(out.points.size()) +
                                  " found no head triangle of the body model (non-finite vertices or landmarks)");
    best.distance_m = std::sqrt(best_d);
    out.points.push_back(best);
  }
  double esq = 0;
  for (Eigen::Index i = 0, k = 0; k < 68; ++k) {
    if (k < 17 && !m.has_contour()) continue;
    esq += (rest_position(m, out.points[std::size_t(detect::kFaceMeshToIbug68[k])]) - dst.col(i)).squaredNorm();
    ++i;
  }
  out.embedded_anchor_rms_m = std::sqrt(esq / double(n));
  return out;
}

}  // namespace vkm::host::face
