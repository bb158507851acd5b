#pragma once
// The Whittaker smoother (penalised least squares) both offline smoothers
// use: over samples y_i at frame offsets o_i with weights w_i >= 0, the
// sequence x that minimises
//     sum_i w_i (x_i - y_i)^2 + lambda sum_i (D x)_i^2,
// D the second divided differences (x_{i-1} - 2 x_i + x_{i+1} without gaps):
// closeness against acceleration, which is what jitter is. The solution is
// linear in y, x = (W + lambda D^T D)^-1 W y, so each smoothed value is a
// weighted sum of the samples; lines are kept exactly, and a sample of
// weight 0 does not pull at all (its neighbours fill it in). A robust
// variant (a Huber loss: absolute distances beyond a floor) is below.
#include <optional>
#include <vector>

#include <Eigen/Dense>

namespace vkm::host::smooth {

// The coefficients c with x at offset 0 = sum_i c_i y_i (c_i = 0 where w_i
// = 0). `offsets` increase strictly and hold 0; `weights` has one per offset,
// finite and >= 0; lambda >= 0. Nothing when those do not hold, or when the
// weighted samples do not pin a line down (fewer than two of positive
// weight, or one sample and it of weight 0): then there is nothing to smooth
// toward. Weights act relative to lambda: samples all of weight c smooth as
// weight 1 with lambda / c.
std::optional<Eigen::VectorXd> whittaker_centre_weights(const std::vector<int>& offsets, const Eigen::VectorXd& weights,
                                                        double lambda);

// The same smoothing made robust: squared distances from the samples up to
// kRobustFloor times their median, absolute beyond (a Huber loss), over
// points y_i (the rows of `values`, one per offset; any dimension). A sample
// far off the others' curve (a keypoint the detector misplaced for a frame,
// the legs swapped) then pulls with a constant force instead of one growing
// with its distance, as the mean distance from the detections measures
// closeness. Solved by iteratively reweighted least squares from the squared
// solution, `passes` times (not to convergence): sample i weighs
// w_i m / max(r_i, kRobustFloor m), r_i its distance from the last solution
// and m the median of those distances, re-estimated each pass. A sample at
// the median distance keeps its weight, so lambda keeps its meaning whatever
// the points' units; those within the floor weigh 1 / kRobustFloor times
// theirs, so noise below it is smoothed less than by the linear smoother.
// The smoothed point at offset 0; nothing on the inputs
// whittaker_centre_weights refuses, or non-finite values of positive weight.
// Rows of weight 0 are not used.
inline constexpr double kRobustFloor = 0.3;  // the most one sample gains: 1 / 0.3 times its weight
std::optional<Eigen::VectorXd> robust_whittaker_centre(const std::vector<int>& offsets, const Eigen::VectorXd& weights,
                                                       double lambda, const Eigen::MatrixXd& values, int passes = 4);

// The half width both offline windows use at `fps` frames per second: 0.4 s,
// at least 4 frames (fewer let the window's ends show), at most 32 (a
// bogus frame rate must not make each frame cost a huge solve; beyond 80
// frames/s the window is then shorter than 0.4 s).
int offline_half_window(double fps);

}  // namespace vkm::host::smooth
