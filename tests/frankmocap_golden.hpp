#pragma once
// The FrankMocap reference arrays (../shared/golden/frankmocap/*.npz) and one
// row's values from them as a fixed-size float vector.
#include <Eigen/Dense>

#include "models/formats/npz.hpp"
#include "tests/golden.hpp"

namespace vkm::test {

inline formats::NpzFile frankmocap_golden(const char* name) {
  return formats::read_npz((golden_dir() / "frankmocap" / name).string());
}

// Values offset .. offset + N - 1 of row `row` (rows along the first axis).
template <int N>
Eigen::Matrix<float, N, 1> golden_row(const formats::NpyArray& a, std::size_t row, std::size_t offset = 0) {
  const std::size_t cols = a.size() / a.dim(0);
  Eigen::Matrix<float, N, 1> v;
  for (int i = 0; i < N; ++i) v[i] = float(a.values[row * cols + offset + i]);
  return v;
}

}  // namespace vkm::test
