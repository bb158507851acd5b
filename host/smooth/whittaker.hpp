#pragma once
// The Whittaker smoother (penalised least squares) both offline smoothers
// use: over samples y_i at frame offsets o_i with weights w_i >= 0, the
// sequence x that minimises
//     sum_i w_i (x_i - y_i)^2 + lambda sum_i (D x)_i^2,
// D the second divided differences (x_{i-1} - 2 x_i + x_{i+1} without gaps):
// closeness against acceleration, which is what jitter is. The solution is
// linear in y, x = (W + lambda D^T D)^-1 W y, so each smoothed value is a
// weighted sum of the samples; lines are kept exactly, and a sample of
// weight 0 does not pull at all (its neighbours fill it in).
#include <optional>
#include <vector>

#include <Eigen/Dense>

namespace vkm::host::smooth {

// The coefficients c with x at offset 0 = sum_i c_i y_i. `offsets` increase
// and hold 0; `weights` has one per offset. Nothing when the weighted samples
// do not pin a line down (fewer than two of positive weight, or one sample
// and it of weight 0): then there is nothing to smooth toward.
std::optional<Eigen::VectorXd> whittaker_centre_weights(const std::vector<int>& offsets, const Eigen::VectorXd& weights,
                                                        double lambda);

}  // namespace vkm::host::smooth
