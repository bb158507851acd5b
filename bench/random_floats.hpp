#pragma once
// Operands for the benchmarks: uniform in [-1, 1), reproducible by seed (the
// kernels' timings do not depend on the values).
#include <cstddef>
#include <random>
#include <vector>

namespace vkm::bench {

inline std::vector<float> random_floats(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> d(-1.f, 1.f);
  std::vector<float> v(n);
  for (float& x : v) x = d(rng);
  return v;
}

}  // namespace vkm::bench
