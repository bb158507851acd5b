#pragma once
// The optimiser's weights and budget (FM-OPT); the terms they weigh are
// described in fit/body_fitter.hpp and written in fit/costs.hpp.
namespace vkm::host::fit {

// What a jaw does (axis-angle about its local axes): it opens (x) up to
// about 35 degrees and closes hardly past rest; it turns sideways (y, z) a
// little. FM-OPT and the face stage keep it within these.
inline constexpr double kJawLow[3] = {-0.05, -0.15, -0.15}, kJawHigh[3] = {0.6, 0.15, 0.15};

struct FitWeights {
  // F_2d, per squared pixel of robust error, and its Geman-McClure scale in
  // pixels; in the coarse stages (coarse_px_per_m) both count units of u
  // pixels instead, so the scale spans 40 u pixels there.
  double keypoints = 1.0;
  double sigma_px = 40;
  // Where the fit has 3D points, stage 0 and stage 1's first half
  // (fit/body_fitter.cpp) count the 2D error of a person larger than this
  // many pixels per metre (about 120 px tall) as on one of this size: in units
  // of u = max(1, s0 / coarse_px_per_m) pixels, s0 the starting camera's
  // scale. 0 turns it off.
  double coarse_px_per_m = 70;
  double face = 0.3;           // face points count less than body and hands
  double mesh = 2000;          // F_mesh, per metre
  double shape = 5;            // ||beta||
  double expression = 5;       // ||psi||^2 (unit-variance directions; 5, not 1: the default model's first direction opens the mouth like the jaw, and the face stage refines both)
  double pose = 10;            // deviation from the initial (regressed or mean) body pose, per radian
  // The body pose's deviation where the initial pose is the person's own fit
  // in the previous frame (FitInput::warm_start, integrate/optimize_integrator.hpp):
  // the temporal term. --smooth offline sets 3 (smooth/offline_smoother.hpp).
  // The jaw's pull toward rest stays `pose`.
  double warm_pose = 10;
  double hand_pose = 1;        // deviation of the fingers from the initial hand pose
  double bend_limit = 1000;     // elbows and knees bending backwards
  double hinge = 300;          // elbows and knees turning about their other two axes
  double joints_3d = 300;      // F_3d in stage 2, per metre
  double world = 3000;         // the detector's 3D body points (BlazePose world landmarks), per metre
  double world_sigma_m = 0.1;  // Geman-McClure scale of that term
};

struct FitOptions {
  int stage1_iterations = 30, stage2_iterations = 15;
  double time_budget_s = 2.0;  // for both stages together (and both starts of a fit without a regressed pose)
  FitWeights weights;
};

}  // namespace vkm::host::fit
