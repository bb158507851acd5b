#include "host/face/face_points.hpp"

#include <algorithm>
#include <map>
#include <stdexcept>

#include "smplx/forward.hpp"

namespace vkm::host::face {
namespace {

// Columns of joint j's nine pose features in posedirs (joints 1..54, (R - I) row-major).
int feature_column(int joint) { return (joint - 1) * 9; }

}  // namespace

FacePoints::FacePoints(const smplx::Model& m) : model_(m), rig_(m) {
  if (int(m.landmark_faces.size()) != smplx::kStaticLandmarks)
    throw std::invalid_argument("the body model has no 51 face landmarks (lmk_faces_idx)");
  for (int l = 0; l < smplx::kStaticLandmarks; ++l) static_[l] = make_landmark(m.landmark_faces[l], m.landmark_bary.row(l).data());
  if (m.has_contour()) {
    contour_.resize(smplx::kContourRows * kContourPoints);
    for (int i = 0; i < smplx::kContourRows * kContourPoints; ++i)
      contour_[i] = make_landmark(m.contour_faces[i], m.contour_bary.row(i).data());
  }
}

FaceLandmark FacePoints::make_landmark(int face, const double* bary) {
  const smplx::Model& m = model_;
  if (face < 0 || face >= m.faces.rows()) throw std::out_of_range("face landmark triangle out of range");
  FaceLandmark l;
  l.bary = Eigen::Vector3d(bary[0], bary[1], bary[2]);
  const int nb = std::min(fit::kBetas, m.num_betas()), ne = std::min(fit::kExpressions, m.num_expression());
  for (int i = 0; i < 3; ++i) {
    const int v = m.faces(face, i);
    auto known = std::find_if(corners_.begin(), corners_.end(), [&](const FaceCorner& c) { return c.vertex == v; });
    if (known != corners_.end()) {
      l.corners[i] = int(known - corners_.begin());
      continue;
    }
    FaceCorner c;
    c.vertex = v;
    c.rest = m.v_template.row(v).transpose();
    c.shape_dirs.setZero(), c.expression_dirs.setZero(), c.free_correctives.setZero();
    for (int r = 0; r < 3; ++r) {
      c.shape_dirs.row(r).head(nb) = m.shapedirs.row(3 * v + r).head(nb);
      if (ne > 0) c.expression_dirs.row(r).head(ne) = m.exprdirs.row(3 * v + r).head(ne);
      c.free_correctives.row(r).head<9>() = m.posedirs.row(3 * v + r).segment<9>(feature_column(smplx::kHead));
      c.free_correctives.row(r).tail<9>() = m.posedirs.row(3 * v + r).segment<9>(feature_column(smplx::kJaw));
    }
    for (smplx::Model::Sparse::InnerIterator it(m.weights, v); it; ++it)
      if (it.value() != 0) c.weights.emplace_back(int(it.col()), it.value());
    corners_.push_back(std::move(c));
    l.corners[i] = int(corners_.size()) - 1;
  }
  return l;
}

void FacePoints::add_face_mesh(const FaceMeshCorrespondence& mesh) {
  if (!mesh_.empty()) throw std::logic_error("the face mesh is already on this model");
  correspondence_ = mesh;
  for (const MeshPointOnModel& p : mesh.points) mesh_.push_back(make_landmark(p.face, p.bary.data()));
}

const FaceLandmark* FacePoints::landmark(int k, int row) const {
  if (k >= kContourPoints) return &static_[k - kContourPoints];
  if (contour_.empty()) return nullptr;
  return &contour_[row * kContourPoints + k];
}

int FacePoints::contour_row_for(const std::array<Eigen::Matrix3d, smplx::kJoints>& local) {
  return smplx::contour_row<double>(std::vector<Eigen::Matrix3d>(local.begin(), local.end()));
}

std::vector<Eigen::Vector3d> FacePoints::corrective_offsets(const std::array<Eigen::Matrix3d, smplx::kJoints>& R) const {
  Eigen::VectorXd features = Eigen::VectorXd::Zero(smplx::kPoseFeatures);
  for (int j = 1; j < smplx::kJoints; ++j) {
    if (j == smplx::kHead || j == smplx::kJaw) continue;
    const Eigen::Matrix3d d = R[j] - Eigen::Matrix3d::Identity();
    for (int e = 0; e < 9; ++e) features[feature_column(j) + e] = d(e / 3, e % 3);
  }
  std::vector<Eigen::Vector3d> out;
  out.reserve(corners_.size());
  for (const FaceCorner& c : corners_) {
    Eigen::Vector3d o;
    for (int r = 0; r < 3; ++r) o[r] = model_.posedirs.row(3 * c.vertex + r).dot(features);
    out.push_back(o);
  }
  return out;
}

}  // namespace vkm::host::face
