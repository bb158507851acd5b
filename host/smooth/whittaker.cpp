#include "host/smooth/whittaker.hpp"

#include <algorithm>
#include <cmath>

namespace vkm::host::smooth {

namespace {

// A = W + lambda D^T D, one row of D per interior sample: the second divided
// difference 2 [x_{i-1} / (h1 (h1 + h2)) - x_i / (h1 h2) + x_{i+1} / (h2 (h1 + h2))],
// h1 and h2 the gaps before and after it. A has five diagonals; it is
// factored as L D L^T (L unit lower triangular with two subdiagonals) and
// solved in O(n) per right-hand side, where a dense factorisation costs
// O(n^3): a 30 frames/s window holds 25 samples, a 60 frames/s one 49.
// A is positive definite once two samples weigh (checked_centre), so no
// pivoting is needed.
class BandedSystem {
 public:
  BandedSystem(const std::vector<int>& offsets, const Eigen::VectorXd& weights, double lambda)
      : d_(weights), l1_(Eigen::VectorXd::Zero(weights.size())), l2_(Eigen::VectorXd::Zero(weights.size())) {
    const int n = int(offsets.size());
    // A's diagonal in d_, its first and second subdiagonals in l1_ (A(i, i-1)) and l2_ (A(i, i-2)).
    for (int i = 1; i + 1 < n; ++i) {
      const double h1 = offsets[std::size_t(i)] - offsets[std::size_t(i - 1)];
      const double h2 = offsets[std::size_t(i + 1)] - offsets[std::size_t(i)];
      const double a = 2 / (h1 * (h1 + h2)), b = -2 / (h1 * h2), c = 2 / (h2 * (h1 + h2));
      d_[i - 1] += lambda * a * a, d_[i] += lambda * b * b, d_[i + 1] += lambda * c * c;
      l1_[i] += lambda * b * a, l1_[i + 1] += lambda * c * b;
      l2_[i + 1] += lambda * c * a;
    }
    // In place: L(i, i-2) = A(i, i-2) / D(i-2); L(i, i-1) = (A(i, i-1) -
    // L(i, i-2) L(i-1, i-2) D(i-2)) / D(i-1); D(i) = A(i, i) - the squares.
    for (int i = 0; i < n; ++i) {
      if (i >= 2) l2_[i] /= d_[i - 2];
      if (i >= 1) l1_[i] = (l1_[i] - (i >= 2 ? l2_[i] * l1_[i - 1] * d_[i - 2] : 0.0)) / d_[i - 1];
      d_[i] -= (i >= 1 ? l1_[i] * l1_[i] * d_[i - 1] : 0.0) + (i >= 2 ? l2_[i] * l2_[i] * d_[i - 2] : 0.0);
    }
  }

  // A^-1 b, one column per right-hand side.
  Eigen::MatrixXd solve(Eigen::MatrixXd b) const {
    const Eigen::Index n = d_.size();
    for (Eigen::Index i = 1; i < n; ++i) {
      b.row(i) -= l1_[i] * b.row(i - 1);
      if (i >= 2) b.row(i) -= l2_[i] * b.row(i - 2);
    }
    for (Eigen::Index i = 0; i < n; ++i) b.row(i) /= d_[i];
    for (Eigen::Index i = n - 2; i >= 0; --i) {
      b.row(i) -= l1_[i + 1] * b.row(i + 1);
      if (i + 2 < n) b.row(i) -= l2_[i + 2] * b.row(i + 2);
    }
    return b;
  }

 private:
  Eigen::VectorXd d_, l1_, l2_;
};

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
  Eigen::VectorXd c = weights.asDiagonal() * BandedSystem(offsets, weights, lambda).solve(e);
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
  // Samples of weight 0 may hold anything (NaN included): zeroed here, they never enter the solve.
  Eigen::MatrixXd y = values;
  for (Eigen::Index i = 0; i < y.rows(); ++i)
    if (weights[i] <= 0) y.row(i).setZero();
  if (!y.allFinite()) return std::nullopt;
  Eigen::VectorXd w = weights;
  Eigen::MatrixXd x = BandedSystem(offsets, w, lambda).solve(w.asDiagonal() * y);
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
    x = BandedSystem(offsets, w, lambda).solve(w.asDiagonal() * y);
  }
  if (!x.allFinite()) return std::nullopt;
  return Eigen::VectorXd(x.row(*centre).transpose());
}

int offline_half_window(double fps) {
  return std::clamp(int(std::lround(0.4 * fps)), 4, 32);
}

}  // namespace vkm::host::smooth
