#pragma once
// The smoothing stage of a video: per tracked person, a causal One-Euro
// filter over the integrated SMPL-X parameters and the camera, and one shape
// for the whole track.
//   - rotations (global orient, 21 body joints, 2 x 15 hand joints, jaw) are
//     filtered as unit quaternions (the sign kept next to the last filtered
//     value, renormalised), so no axis-angle wrap-around can flip a joint;
//   - expression as it is; the camera as (log S, Tx / S0, Ty / S0) from the
//     image-space weak perspective image_xy = S p_xy + T, S0 the track's first
//     S: in model units like the pose, so one speed coefficient suits both;
//   - betas: the running mean of the track's per-frame betas (the body's shape
//     does not change; its estimate's variance falls as 1/n).
// A track not seen for `forget_after_s` starts over.
#include "host/frame_result.hpp"
#include "host/smooth/one_euro.hpp"
#include "host/smooth/track_shape.hpp"
#include "host/track/track_memory.hpp"

namespace vkm::host::smooth {

// offline: the window smoother (window_smoother.hpp) instead of this one.
enum class SmoothLevel { none, light, strong, offline };

struct SmootherSettings {
  // One setting for all: rotations move their quaternions' components at
  // about half their angular speed (rad/s), the camera its (Tx/S, Ty/S) at
  // the body's speed in metres/s, so the speed coefficient reads alike.
  OneEuroSettings motion;
  double forget_after_s = 1.0;
  bool track_shape = true;  // one (running-mean) shape per track
};

// The settings behind --smooth light|strong (none: no smoothing at all).
SmootherSettings smoother_settings(SmoothLevel level);

class MotionSmoother {
 public:
  explicit MotionSmoother(SmootherSettings settings) : settings_(settings) {}

  // Smooths the parameters and `body_camera` of every tracked person
  // (track_id >= 0) of a frame taken at `seconds`; untracked people pass.
  void smooth(std::vector<PersonResult>& people, double seconds);

 private:
  struct TrackState {
    OneEuroFilter rotations, expression, camera;
    TrackShape shape;
    double scale_ref = 0;  // the camera's S when the track started
  };
  SmootherSettings settings_;
  track::TrackMemory<TrackState> tracks_{settings_.forget_after_s};
};

}  // namespace vkm::host::smooth
