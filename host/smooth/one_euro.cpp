#include "host/smooth/one_euro.hpp"

#include <cmath>
#include <numbers>

namespace vkm::host::smooth {

double OneEuroFilter::alpha(double cutoff, double dt) {
  const double tau = 1.0 / (2 * std::numbers::pi * cutoff);
  return 1.0 / (1.0 + tau / dt);
}

Eigen::VectorXd OneEuroFilter::filter(const Eigen::VectorXd& x, double t) {
  if (!started_ || t <= t_ || x.size() != x_hat_.size()) {
    started_ = true;
    t_ = t;
    x_hat_ = x;
    dx_hat_ = Eigen::VectorXd::Zero(x.size());
    return x_hat_;
  }
  const double dt = t - t_;
  t_ = t;
  const double a_d = alpha(settings_.d_cutoff, dt);
  dx_hat_ = a_d * (x - x_hat_) / dt + (1 - a_d) * dx_hat_;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double a = alpha(settings_.min_cutoff + settings_.beta * std::abs(dx_hat_[i]), dt);
    x_hat_[i] = a * x[i] + (1 - a) * x_hat_[i];
  }
  return x_hat_;
}

}  // namespace vkm::host::smooth
