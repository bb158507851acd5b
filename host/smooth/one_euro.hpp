#pragma once
// The One-Euro filter (Casiez, Roussel and Vogel, CHI 2012): a first-order
// low-pass whose cut-off rises with the signal's speed, so slow motion (where
// jitter shows) is smoothed hard and fast motion follows with little lag.
//   alpha(fc, dt) = 1 / (1 + 1 / (2 pi fc dt))
//   dx_hat = lowpass(dx / dt, alpha(d_cutoff)),   fc = min_cutoff + beta |dx_hat|
//   x_hat  = lowpass(x, alpha(fc))
// One filter holds a vector; each component has its own speed and cut-off.
// Causal: a value depends only on this sample and the filter's past.
#include <Eigen/Dense>

namespace vkm::host::smooth {

struct OneEuroSettings {
  double min_cutoff = 1.0;  // Hz: the cut-off when still
  double beta = 0.5;        // how fast the cut-off rises with speed (per unit/s)
  double d_cutoff = 1.0;    // Hz: the speed estimate's own low-pass
};

class OneEuroFilter {
 public:
  explicit OneEuroFilter(OneEuroSettings settings = {}) : settings_(settings) {}

  // The filtered value of `x` at time `t` (seconds, increasing). The first
  // sample passes through; a non-increasing time restarts the filter.
  Eigen::VectorXd filter(const Eigen::VectorXd& x, double t);
  bool started() const { return started_; }
  // The last filtered value (to align a new sample to it, e.g. a quaternion's sign).
  const Eigen::VectorXd& value() const { return x_hat_; }

  static double alpha(double cutoff, double dt);

 private:
  OneEuroSettings settings_;
  bool started_ = false;
  double t_ = 0;
  Eigen::VectorXd x_hat_, dx_hat_;
};

}  // namespace vkm::host::smooth
