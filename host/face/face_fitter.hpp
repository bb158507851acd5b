#pragma once
// The face module: one small Ceres problem per face that turns face points
// into SMPL-X jaw_pose and expression, with the head's local rotation
// refined, for a body that integration has already placed. The points are
// MediaPipe's 468-point face mesh where built-in detection gives it and the
// model has the mesh registered (mesh_correspondence.hpp), otherwise
// OpenPose's 70 face points (keypoint JSON):
//   min  sum_k c_k/sigma^2 rho(|s X_k(head, jaw, psi)_xy + t - x_k|)
//        + |psi / sigma_psi|^2 + |(jaw - jaw0) / sigma_jaw|^2
//        + |(head - head0) / sigma_head|^2 + w_limit |jaw outside its limits|^2
// X_k the model's landmark for point k (face_points.hpp) skinned through the
// body's chain, rho Geman-McClure, sigma the points' noise scale (1.5% of the
// face's size, at least 1 px); c_k the confidences, scaled by 68/N for N
// mesh points so that the priors weigh the same against either set. The camera (s, t) is the body's and stays
// fixed, so the face is consistent with the body's mesh and keypoints (the
// head's rotation absorbs a head a little off). Faces with too few confident
// points are left as integration made them (status says which).
#include <Eigen/Dense>

#include <vector>

#include "host/body_params.hpp"
#include "host/face/face_points.hpp"
#include "host/fit/arm_fitter.hpp"
#include "host/person.hpp"

namespace vkm::host::face {

struct FaceFitOptions {
  double expression_sigma = 1.0;  // each coefficient ~ N(0, sigma^2): the model's directions are unit-variance
  double jaw_open_sigma = 0.35;   // rad, about the jaw's x axis (the mouth opening)
  double jaw_side_sigma = 0.05;   // rad, about y and z (the jaw hardly turns sideways)
  double head_sigma = 0.5;        // rad, around the head rotation integration gave
  double jaw_limit_weight = 1e4;  // per rad^2 outside fit::kJawLow..kJawHigh
  double confidence = 0.3;        // points below it are not used
  int min_points = 30;            // of the 68 with a landmark (the same share of the mesh's 468); fewer: not fitted
  int max_iterations = 40;
};

enum class FaceStatus { fitted, too_few_points, no_face_points };

// Where a face fit starts, when not from the body's own jaw and expression.
struct FaceStart {
  Eigen::Vector3f jaw = Eigen::Vector3f::Zero();
  Eigen::Matrix<float, fit::kExpressions, 1> expression = Eigen::Matrix<float, fit::kExpressions, 1>::Zero();
};
const char* to_string(FaceStatus status);
const char* reason(FaceStatus status);  // why a face was not fitted ("" when it was)

struct FaceFit {
  FaceStatus status = FaceStatus::no_face_points;
  int points = 0;  // the points used
  bool mesh = false;  // the 468 face-mesh points (else OpenPose's 68)
  Eigen::Vector3f head_local = Eigen::Vector3f::Zero();  // joint 15's local rotation (axis-angle)
  Eigen::Vector3f jaw = Eigen::Vector3f::Zero();
  Eigen::Matrix<float, fit::kExpressions, 1> expression = Eigen::Matrix<float, fit::kExpressions, 1>::Zero();
  fit::Camera camera = fit::Camera::Zero();  // the face's camera after the fit
  double error_px = -1;  // mean distance of the used points to the fitted landmarks
  double milliseconds = 0;
  int iterations = 0;  // the solver's
};

// The body with a fitted face: the head's local rotation (body_pose and
// body_pose_72), jaw and expression from `fit`.
void apply_face(BodyParams& body, const FaceFit& fit);

class FaceFitter {
 public:
  // With `mesh`, MediaPipe's canonical face mesh, its 468 points are
  // registered onto the model (once, here) and used where a fit is given them.
  explicit FaceFitter(const smplx::Model& model, FaceFitOptions options = {},
                      const formats::CanonicalFaceMesh* mesh = nullptr);

  // `face` holds OpenPose's 70 face points, `mesh` the 468 face-mesh points
  // (image pixels, confidence; empty when there are none). The solver starts
  // from `start` where given (a track's last face), else from the body's jaw
  // and expression; the priors stay centred on the body's jaw and a neutral
  // expression either way, so a video's faces cannot drift from frame to frame.
  FaceFit fit(const BodyParams& body, const fit::Camera& camera, const std::vector<Keypoint>& face,
              const std::vector<Keypoint>& mesh = {}, const FaceStart* start = nullptr) const;
  // The 68 landmarks of a body with that head, jaw and expression, projected (rows of points without a landmark: NaN).
  Eigen::Matrix<double, kFacePoints, 2> project(const BodyParams& body, const fit::Camera& camera) const;
  // The 468 face-mesh points of such a body, projected (needs the mesh).
  Eigen::Matrix<double, Eigen::Dynamic, 2> project_mesh(const BodyParams& body, const fit::Camera& camera) const;
  const FacePoints& points() const { return points_; }

 private:
  Eigen::Matrix<double, Eigen::Dynamic, 2> project_landmarks(const BodyParams& body, const fit::Camera& camera,
                                                             const std::vector<const FaceLandmark*>& landmarks) const;
  FacePoints points_;
  FaceFitOptions options_;
};

}  // namespace vkm::host::face
