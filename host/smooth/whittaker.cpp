#include "host/smooth/whittaker.hpp"

#include <algorithm>
#include <cmath>

namespace vkm::host::smooth {

std::optional<Eigen::VectorXd> whittaker_centre_weights(const std::vector<int>& offsets, const Eigen::VectorXd& weights,
                                                        double lambda) {
  const int n = int(offsets.size());
  const auto centre = std::find(offsets.begin(), offsets.end(), 0);
  if (centre == offsets.end() || weights.size() != n || !(lambda >= 0)) return std::nullopt;
  for (int i = 1; i < n; ++i)
    if (offsets[std::size_t(i)] <= offsets[std::size_t(i - 1)]) return std::nullopt;  // a zero gap divides by zero
  if (!weights.allFinite() || (weights.array() < 0).any()) return std::nullopt;
  const int positive = int((weights.array() > 0).count());
  if (positive < std::min(n, 2)) return std::nullopt;
  if (lambda == 0) {  // nothing penalised: every weighted sample is its own value
    if (weights[centre - offsets.begin()] <= 0) return std::nullopt;
    Eigen::VectorXd e = Eigen::VectorXd::Zero(n);
    e[centre - offsets.begin()] = 1;
    return e;
  }
  // A = W + lambda D^T D, one row of D per interior sample: the second divided
  // difference 2 [x_{i-1} / (h1 (h1 + h2)) - x_i / (h1 h2) + x_{i+1} / (h2 (h1 + h2))],
  // h1 and h2 the gaps before and after it.
  Eigen::MatrixXd A = weights.asDiagonal();
  for (int i = 1; i + 1 < n; ++i) {
    const double h1 = offsets[std::size_t(i)] - offsets[std::size_t(i - 1)];
    const double h2 = offsets[std::size_t(i + 1)] - offsets[std::size_t(i)];
    const Eigen::Vector3d d(2 / (h1 * (h1 + h2)), -2 / (h1 * h2), 2 / (h2 * (h1 + h2)));
    A.block<3, 3>(i - 1, i - 1) += lambda * d * d.transpose();
  }
  // x_centre = e_c^T A^-1 W y = (W A^-1 e_c) . y, A symmetric.
  Eigen::VectorXd e = Eigen::VectorXd::Zero(n);
  e[centre - offsets.begin()] = 1;
  Eigen::VectorXd c = weights.asDiagonal() * A.ldlt().solve(e);
  if (!c.allFinite()) return std::nullopt;
  return c;
}

int offline_half_window(double fps) {
  return std::clamp(int(std::lround(0.4 * fps)), 4, 32);
}

}  // namespace vkm::host::smooth
