#pragma once
// Integration by optimisation (the paper's FM-OPT, Eq. 9), with Ceres on the
// CPU: the whole-body SMPL-X pose, shape and a weak-perspective camera are
// fitted to 2D keypoints (OpenPose order) and, when the hand module ran, to
// its hand meshes placed at the body's wrists:
//   stage 0:  F_2d of the body, camera and orientation alone (no regressed start)
//   stage 1:  F_2d + F_pri [+ F_world]: 1a the body (hands held), 1b everything
//   stage 2:  F_2d + F_mesh + F_pri + F_3d (3D joints kept near stage 1) [+ F_world]
// F_world, when the detector gives 3D body points (BlazePose's world
// landmarks), ties the body's joints relative to its pelvis to them: the
// depth that 2D keypoints cannot see.
// F_2d is robust (Geman-McClure, scale in pixels) and confidence-weighted;
// with F_world, stages 0 and 1a count a large person's 2D error as on one of
// 70 px per metre (FitWeights::coarse_px_per_m), so that the 3D points place
// the limbs before the pixels decide;
// F_pri = shape ||beta||^2 + deviation from the regressed (or mean) pose +
// elbows and knees as one-way hinges. SMPL-X is evaluated only where the costs
// look: its joints (linear in beta) and the few vertices behind the extra
// keypoints, the face landmarks and a sample of the hand meshes (linear blend
// skinning; pose correctives, which move these vertices by millimetres, are
// left out of the fit and applied by the final skinning).
#include <Eigen/Dense>

#include <memory>
#include <optional>
#include <vector>

#include "host/body_params.hpp"
#include "host/fit/fit_options.hpp"
#include "host/person.hpp"
#include "smplx/model.hpp"

namespace vkm::host::fit {

struct Rig;  // the model reduced to what the costs read (fit/rig.hpp)

// Everything the optimiser starts from and fits to, in image pixels.
struct FitInput {
  std::vector<Keypoint> keypoints;  // OpenPose order: BODY_25, left hand, right hand, face 70
  // The regression's result (FM-OPT); without it the fit starts twice, from
  // the mean pose and with the arms down (each with half the time budget),
  // and keeps the arms-down result where its data_cost is below 0.8 times
  // the other's. Without `camera`, the camera starts from the torso keypoints.
  std::optional<BodyParams> regressed;
  std::optional<Eigen::Vector3d> camera;  // (s, tx, ty): image = s * (x, y) + t
  // `regressed` is the person's own fit in the previous frame: the body
  // pose's deviation from it (the temporal term) weighs warm_pose, not pose.
  bool warm_start = false;
  bool left_hand_regressed = false, right_hand_regressed = false;
  // Optional: BODY_25 points in metres relative to the mid-hip (image axes),
  // from a detector that estimates them; confidences are the keypoints'.
  std::vector<Eigen::Vector3f> world;
};

struct FitResult {
  BodyParams params;
  Eigen::Vector3d camera;           // (s, tx, ty) in image pixels
  // The error fields are those of the start that was kept (FitInput::regressed).
  double stage1_error_px = 0;       // mean 2D error over keypoints with confidence > 0.3
  double stage2_error_px = 0;
  double initial_error_px = 0;
  // The robust body-keypoint and 3D-point terms at the result, without the
  // priors: how well it explains the detections, comparable between fits of
  // one input from different starts.
  double data_cost = 0;
  int iterations = 0;  // all starts together
  double ms = 0;
};

class BodyFitter {
 public:
  explicit BodyFitter(const smplx::Model& model);
  ~BodyFitter();

  FitResult fit(const FitInput& input, const FitOptions& options = {}) const;

  // The fitted model's keypoints (OpenPose order, 118: no face contour) in image pixels.
  Eigen::Matrix<double, Eigen::Dynamic, 2> project(const BodyParams& params, const Eigen::Vector3d& camera) const;
  // The same keypoints in model space (metres, after the global rotation).
  Eigen::Matrix<double, Eigen::Dynamic, 3> points_3d(const BodyParams& params) const;
  // OpenPose index (0..136) of each of the 118 model keypoints.
  static int keypoint_index(int model_point);

 private:
  std::unique_ptr<Rig> rig_;
};

}  // namespace vkm::host::fit
