#include "host/smooth/whittaker.hpp"

#include <algorithm>
#include <cmath>

namespace vkm::host::smooth {

namespace {

// A = W + lambda D^T D, one row of D per interior sample: the second divided
// difference 2 [x_{i-1} / (h1 (h1 + h2)) - x_i / (h1 h2) + x_{i+1} / (h2 (h1 + h2))],
// h1 and h2 the gaps before and after it.
Eigen::MatrixXd system_matrix(const std::vector<int>& offsets, const Eigen::VectorXd& weights, double lambda) {
  const int n = int(offsets.size());
  Eigen::MatrixXd A = weights.asDiagonal();
  for (int i = 1; i + 1 < n; ++i) {
    const double h1 = offsets[std::size_t(i)] - offsets[std::size_t(i - 1)];
    const double h2 = offsets[std::size_t(i + 1)] - offsets[std::size_t(i)];
    const Eigen::Vector3d d(2 / (h1 * (h1 + h2)), -2 / (h1 * h2), 2 / (h2 * (h1 + h2)));
    A.block<3, 3>(i - 1, i - 1) += lambda * d * d.transpose();
  }
  return A;
}

// Where the centre sample is, when the input is valid (see the header).
std::optional<int> checked_centre(const std::vector<int>& offsets, const Eigen::VectorXd& weights, double lambda) {
  const int n = int(offsets.size());
  const auto centre = std::find(offsets.begin(), offsets.end(), 0);
  if (centre == offsets.end() || weights.size() != n || !(lambda >= 0)) return std::nullopt;
  for (int i = 1; i < n; ++i)
    if (offsets[std::size_t(i)] <= offsets[std::size_t(i - 1)]) return std::nullopt;  // a zero gap divides by zero
  if (!weights.allFinite() || (weights.array() < 0).any()) return std::nullopt;
  const int positive = int((weights.array() > 0).count());
  if (positive < std::min(n, 2)) return std::nullopt;
  return int(centre - offsets.begin());
}

}  // namespace

std::optional<Eigen::VectorXd> whittaker_centre_weights(const std::vector<int>& offsets, const Eigen::VectorXd& weights,
                                                        double lambda) {
  const std::optional<int> centre = checked_centre(offsets, weights, lambda);
  if (!centre) return std::nullopt;
  Eigen::VectorXd e = Eigen::VectorXd::Zero(weights.size());
  e[*centre] = 1;
  if (lambda == 0) {  // nothing penalised: every weighted sample is its own value
    if (weights[*centre] <= 0) return std::nullopt;
    return e;
  }
  // x_centre = e_c^T A^-1 W y = (W A^-1 e_c) . y, A symmetric.
  Eigen::VectorXd c = weights.asDiagonal() * system_matrix(offsets, weights, lambda).ldlt().solve(e);
  if (!c.allFinite()) return std::nullopt;
  return c;
}

std::optional<Eigen::VectorXd> robust_whittaker_centre(const std::vector<int>& offsets, const Eigen::VectorXd& weights,
                                                       double lambda, const Eigen::MatrixXd& values, int passes) {
  const std::optional<int> centre = checked_centre(offsets, weights, lambda);
  if (!centre || values.rows() != weights.size() || passes < 0) return std::nullopt;
  if (lambda == 0) {
    if (weights[*centre] <= 0) return std::nullopt;
    return Eigen::VectorXd(values.row(*centre).transpose());
  }
  // Samples of weight 0 may hold anything: they are never read.
  Eigen::MatrixXd y = values;
  for (Eigen::Index i = 0; i < y.rows(); ++i)
    if (weights[i] <= 0) y.row(i).setZero();
  if (!y.allFinite()) return std::nullopt;
  Eigen::VectorXd w = weights;
  Eigen::MatrixXd x = system_matrix(offsets, w, lambda).ldlt().solve(w.asDiagonal() * y);
  std::vector<double> distances;
  for (int pass = 0; pass < passes && x.allFinite(); ++pass) {
    const Eigen::VectorXd r = (x - y).rowwise().norm();
    distances.clear();
    for (Eigen::Index i = 0; i < r.size(); ++i)
      if (weights[i] > 0) distances.push_back(r[i]);
    auto middle = distances.begin() + std::ptrdiff_t(distances.size() / 2);
    std::nth_element(distances.begin(), middle, distances.end());
    const double median = *middle;
    // Every sample on the smoothed curve (a line, say): nothing to reweigh.
    if (!(median > 1e-9 * (1 + y.cwiseAbs().maxCoeff()))) break;
    for (Eigen::Index i = 0; i < w.size(); ++i)
      w[i] = weights[i] * median / std::max(r[i], kRobustFloor * median);
    x = system_matrix(offsets, w, lambda).ldlt().solve(w.asDiagonal() * y);
  }
  if (!x.allFinite()) return std::nullopt;
  return Eigen::VectorXd(x.row(*centre).transpose());
}

int offline_half_window(double fps) {
  return std::clamp(int(std::lround(0.4 * fps)), 4, 32);
}

}  // namespace vkm::host::smooth
