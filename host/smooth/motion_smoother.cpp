#include "host/smooth/motion_smoother.hpp"

#include <cmath>

#include "host/smooth/motion_vector.hpp"

namespace vkm::host::smooth {
namespace {

// --smooth light and strong (measured on vtest.avi: bench/README.md).
constexpr double kLightCutoff = 3.0, kLightBeta = 10.0;
constexpr double kStrongCutoff = 1.0, kStrongBeta = 2.0;

}  // namespace

SmootherSettings smoother_settings(SmoothLevel level) {
  SmootherSettings s;
  s.motion = level == SmoothLevel::strong ? OneEuroSettings{kStrongCutoff, kStrongBeta, 1.0}
                                          : OneEuroSettings{kLightCutoff, kLightBeta, 1.0};
  return s;
}

void MotionSmoother::smooth(std::vector<PersonResult>& people, double seconds) {
  tracks_.forget_stale(seconds);
  for (PersonResult& person : people) {
    const int id = person.detection.track_id;
    if (id < 0) continue;
    TrackState& state = tracks_.seen(id, seconds, [this] {
      return TrackState{OneEuroFilter(settings_.motion), OneEuroFilter(settings_.motion), OneEuroFilter(settings_.motion)};
    });
    BodyParams& p = person.params;

    // Rotations as quaternions, each kept on the last filtered value's side.
    const Eigen::VectorXd q = rotation_quaternions(p, state.rotations.started() ? &state.rotations.value() : nullptr);
    set_rotations(p, state.rotations.filter(q, seconds));

    p.expression = state.expression.filter(p.expression.cast<double>(), seconds).cast<float>();

    if (settings_.track_shape) {
      state.shape.add(p.betas);
      p.betas = state.shape.mean();
    }

    // The camera in image terms (the crop moves from frame to frame).
    if (state.scale_ref <= 0) state.scale_ref = image_scale(person);
    if (const auto c = camera_coordinates(person, state.scale_ref))
      set_camera(person, state.camera.filter(*c, seconds), state.scale_ref);
  }
}

}  // namespace vkm::host::smooth
