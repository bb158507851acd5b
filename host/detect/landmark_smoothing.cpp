#include "host/detect/landmark_smoothing.hpp"

#include <cmath>
#include <numbers>

namespace vkm::host::detect {
namespace {

double alpha(double cutoff, double dt) { return 1.0 / (1.0 + 1.0 / (2 * std::numbers::pi * cutoff * dt)); }

}  // namespace

void LandmarkSmoother::apply(double seconds, double object_scale, std::vector<double>& values) {
  if (raw_.size() != values.size() || !(seconds > seconds_) || !(object_scale > 0)) {
    raw_ = filtered_ = values;
    speed_.assign(values.size(), 0.0);
    seconds_ = seconds;
    return;
  }
  const double dt = seconds - seconds_;
  seconds_ = seconds;
  const double a_speed = alpha(parameters_.derivate_cutoff, dt);
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double speed = (values[i] - raw_[i]) / object_scale / dt;
    speed_[i] = a_speed * speed + (1 - a_speed) * speed_[i];
    const double a = alpha(parameters_.min_cutoff + parameters_.beta * std::abs(speed_[i]), dt);
    raw_[i] = values[i];
    filtered_[i] = a * values[i] + (1 - a) * filtered_[i];
    values[i] = filtered_[i];
  }
}

}  // namespace vkm::host::detect
