#include "compute/gemv.hpp"

#include <algorithm>

#include "compute/context.hpp"
#include "compute/device.hpp"
#include "compute/error.hpp"
#include "compute/sequence.hpp"
#include "shaders/shader_ids.hpp"

namespace vkm {
namespace {

constexpr uint32_t kRowsPerLane = 2;

// Matches shaders/gemv.comp.
struct GemvPush {
  uint32_t M, K, Kq, ldx, ldy, n0, activation;
};

}  // namespace

Gemv::Gemv(Context& ctx, uint32_t M, uint32_t K, std::span<const float> weights, std::span<const float> bias)
    : ctx_(ctx), M_(M), K_(K), Kq_((K + 3) / 4), subgroup_(ctx.device().info().subgroup_size), weights_(ctx, 16),
      bias_(ctx, 4) {
  if (!ctx.device().info().runs_shuffle_kernels())
    throw Error("Gemv needs subgroup shuffles and a subgroup size that is a multiple of 4");
  if (M == 0 || K == 0) throw Error("Gemv: empty weight matrix");
  if (weights.size() != std::size_t(M) * K) throw Error("Gemv: weight count does not match M x K");
  if (!bias.empty() && bias.size() != M) throw Error("Gemv: bias count does not match M");
  std::vector<float> packed(std::size_t(M) * Kq_ * 4, 0.f);  // rows padded with zeros to Kq quads
  for (uint32_t m = 0; m < M; ++m)
    std::copy_n(weights.begin() + std::size_t(m) * K, K, packed.begin() + std::size_t(m) * Kq_ * 4);
  weights_ = Tensor::from<float>(ctx, packed);
  std::vector<float> b(bias.begin(), bias.end());
  b.resize(M, 0.f);
  bias_ = Tensor::from<float>(ctx, b);
}

void Gemv::record(Sequence& seq, const Tensor& x, const Tensor& y, uint32_t N, Activation activation) const {
  if (N == 0) return;
  if (activation == Activation::prelu) throw Error("Gemv: PReLU is fused in the GEMM only");
  if (x.bytes() < uint64_t(K_) * N * 4) throw Error("Gemv: input smaller than K x N");
  if (y.bytes() < uint64_t(M_) * N * 4) throw Error("Gemv: output smaller than M x N");
  const uint32_t groups = (M_ + subgroup_ * kRowsPerLane - 1) / (subgroup_ * kRowsPerLane);
  for (uint32_t n0 = 0; n0 < N; n0 += kMaxColumnsPerDispatch) {
    const uint32_t columns = std::min(kMaxColumnsPerDispatch, N - n0);
    seq.dispatch(ctx_.kernel(shaders::id::gemv), {texels(weights_, 4), texels(x), texels(bias_), out(y)},
                 GemvPush{M_, K_, Kq_, N, N, n0, uint32_t(activation)}, {groups, 1, 1},
                 {subgroup_, kRowsPerLane, columns});
  }
}

}  // namespace vkm
