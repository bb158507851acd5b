#pragma once
// Where OpenPose's 70 face points sit on an SMPL-X model, and how they move:
// points 17..67 (brows, nose, eyes, mouth) are the model file's 51 static
// landmarks, points 0..16 (the jaw line) its 17 contour landmarks, whose row
// of the dynamic tables follows the head's yaw (smplx::contour_row). Points
// 68 and 69 (the pupils) have no landmark in the model and are not used.
// MediaPipe's 468 face-mesh points, once registered onto the model
// (mesh_correspondence.hpp), are landmarks of the same kind.
//
// A landmark is a barycentric point of a triangle; like the smplx package,
// its three corners are posed first and then combined. Each corner keeps
// what the face fit varies: its shape and expression directions, its
// skinning weights, and the pose-corrective directions of the two joints the
// fit turns (head 15 and jaw 22, 18 features). The other joints' correctives
// are constant during a fit and are added as one offset per corner
// (corrective_offsets()). That makes the fit's landmarks those of the
// forward pass, pose correctives included (tests/host/face/test_face.cpp).
#include <array>
#include <vector>

#include "host/face/mesh_correspondence.hpp"
#include "host/fit/rig.hpp"
#include "smplx/model.hpp"

namespace vkm::host::face {

constexpr int kFacePoints = 68;     // OpenPose face points with a model landmark (0..67)
constexpr int kContourPoints = 17;  // 0..16
constexpr int kFreeFeatures = 18;   // (R - I) of the head and the jaw, row-major

struct FaceCorner {
  int vertex = 0;                                          // model vertex
  Eigen::Vector3d rest;                                    // template
  Eigen::Matrix<double, 3, fit::kBetas> shape_dirs;        // zero past the model's betas
  Eigen::Matrix<double, 3, fit::kExpressions> expression_dirs;
  Eigen::Matrix<double, 3, kFreeFeatures> free_correctives;  // head's 9 features, then the jaw's
  std::vector<std::pair<int, double>> weights;             // (joint, skinning weight), all of them
};

struct FaceLandmark {
  std::array<int, 3> corners{};  // into FacePoints::corners()
  Eigen::Vector3d bary;
};

class FacePoints {
 public:
  explicit FacePoints(const smplx::Model& model);

  const fit::Rig& rig() const { return rig_; }  // the skeleton (rest joints as a function of beta)
  const std::vector<FaceCorner>& corners() const { return corners_; }
  bool has_contour() const { return !contour_.empty(); }
  // Landmark of OpenPose face point k (0..67) for a contour row (0..78);
  // nullptr for a contour point of a model without the dynamic tables.
  const FaceLandmark* landmark(int k, int contour_row) const;
  // The contour row for the body's local rotations (pelvis .. neck used).
  static int contour_row_for(const std::array<Eigen::Matrix3d, smplx::kJoints>& local_rotations);
  // Per corner, the pose correctives of every joint but the head and the jaw
  // for these local rotations (all 55; the hands' include their mean pose).
  std::vector<Eigen::Vector3d> corrective_offsets(const std::array<Eigen::Matrix3d, smplx::kJoints>& local_rotations) const;

  // MediaPipe's face-mesh points as landmarks (call once, before any fit).
  void add_face_mesh(const FaceMeshCorrespondence& mesh);
  bool has_mesh() const { return !mesh_.empty(); }
  int mesh_points() const { return int(mesh_.size()); }
  const FaceLandmark& mesh_landmark(int i) const { return mesh_[std::size_t(i)]; }
  const FaceMeshCorrespondence& mesh_correspondence() const { return correspondence_; }

 private:
  const smplx::Model& model_;
  fit::Rig rig_;
  std::vector<FaceCorner> corners_;
  std::array<FaceLandmark, kFacePoints - kContourPoints> static_{};  // points 17..67
  std::vector<FaceLandmark> contour_;                               // row * 17 + point
  std::vector<FaceLandmark> mesh_;                                  // face-mesh point i
  FaceMeshCorrespondence correspondence_;
  FaceLandmark make_landmark(int face, const double* bary);
};

}  // namespace vkm::host::face
