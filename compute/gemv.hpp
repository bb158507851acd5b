#pragma once
// y = act(W x + b) for a weight matrix W [M][K] and a few columns x [K][N]:
// a fully connected layer at a small batch (shaders/gemv.comp). Columns go in
// dispatches of up to 8; W is packed once in quads of k for RGBA texel
// fetches. Needs DeviceInfo::runs_shuffle_kernels(); otherwise use Gemm.
#include <cstdint>
#include <span>
#include <vector>

#include "compute/activation.hpp"
#include "compute/tensor.hpp"

namespace vkm {

class Context;
class Sequence;

class Gemv {
 public:
  static constexpr uint32_t kMaxColumnsPerDispatch = 8;

  // weights [M][K] row-major, bias [M] (or empty: zero).
  Gemv(Context& context, uint32_t M, uint32_t K, std::span<const float> weights, std::span<const float> bias);

  uint32_t rows() const { return M_; }
  uint32_t depth() const { return K_; }
  // x [K][N] (row-major, N columns) -> y [M][N].
  void record(Sequence& seq, const Tensor& x, const Tensor& y, uint32_t N, Activation activation = Activation::none) const;

 private:
  Context& ctx_;
  uint32_t M_, K_, Kq_, subgroup_;
  Tensor weights_, bias_;
};

}  // namespace vkm
