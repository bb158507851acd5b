#pragma once
// The eyes' rotations (SMPL-X leye_pose, reye_pose) from MediaPipe's iris
// centres, for a body whose head the face stage has placed. What is
// observed is the iris centre's offset from the middle of the eye's corners
// (face-mesh points 33 and 133 for the right eye, 362 and 263 for the left),
// so neither the face fit's residual nor where a model puts its eye joints
// enters (the generated default model's sit 18 mm outside its eye corners).
// The eye is a ball of the model's eyeball radius r (its vertices skinned to
// the eye joint; 12 mm where the model has none) whose iris, at rest, lies
// a = 4 mm in front of the corners' middle (MediaPipe's canonical face mesh
// puts the eyelids' middle 3.6 mm in front of it): the ball's centre is
// a - r along the gaze. Turned by e, the offset in the image is
//   o(e) = s (R_head (r R(e) f - (r - a) f))_xy
// R_head the head's world rotation (the eyes' parent), f = +z the rest gaze
// (SMPL-X's faces look along +z), s the body camera's scale, e the eye's
// local rotation about x and y only (an eye does not roll). A turned head
// moves a resting iris by s a sin(turn): the fit does not read that as gaze.
//   min_e |o(e) - (iris - corners' middle)|^2 / sigma^2 + |e / sigma_eye|^2
// with sigma a fifth of the iris's diameter in the image (at least half a
// pixel) and e kept within max_angle (a soft limit, as the jaw's).
#include <Eigen/Dense>

#include <vector>

#include "host/body_params.hpp"
#include "host/fit/arm_fitter.hpp"
#include "host/fit/rig.hpp"
#include "host/person.hpp"

namespace vkm::host::face {

struct EyeFitOptions {
  double eye_sigma = 0.35;   // rad: the prior on each eye's rotation
  double max_angle = 0.7;    // rad about x or y; beyond it a steep penalty
  double confidence = 0.3;   // iris points below it are not used
  int max_iterations = 20;
};

enum class EyeStatus { fitted, no_iris, no_eye_corners, face_not_fitted };
const char* to_string(EyeStatus status);

struct EyeFit {
  EyeStatus status = EyeStatus::no_iris;
  Eigen::Vector3f left = Eigen::Vector3f::Zero(), right = Eigen::Vector3f::Zero();  // leye_pose, reye_pose
  double error_px = -1;  // mean distance of the iris centres to the fitted eyes' (-1: not fitted)
  double milliseconds = 0;
};

class EyeFitter {
 public:
  explicit EyeFitter(const smplx::Model& model, EyeFitOptions options = {});

  // `iris`: kIrisKeypoints points (the right eye's 5, then the left's; empty:
  // none); `mesh`: the 468 face-mesh points (the eyes' corners).
  EyeFit fit(const BodyParams& body, const fit::Camera& camera, const std::vector<Keypoint>& iris,
             const std::vector<Keypoint>& mesh) const;
  // Where this body's irises are in the image relative to the middle of
  // their eyes' corners (right eye, then left): o(e) above.
  std::array<Eigen::Vector2d, 2> iris_offsets(const BodyParams& body, const fit::Camera& camera) const;
  double eyeball_radius() const { return radius_; }
  static constexpr double kIrisAhead = 0.004;  // a (m): the resting iris in front of the corners' middle

 private:
  fit::Rig rig_;
  double radius_;
  EyeFitOptions options_;
};

}  // namespace vkm::host::face
