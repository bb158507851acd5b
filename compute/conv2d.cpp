#include "compute/conv2d.hpp"

#include <algorithm>
#include <cmath>

#include "compute/context.hpp"
#include "compute/error.hpp"
#include "compute/sequence.hpp"
#include "shaders/shader_ids.hpp"

namespace vkm {
namespace {

// Matches shaders/conv_params.glsl.
struct ConvPush {
  uint32_t C, N, H, W;
  uint32_t kh, kw, sh, sw;
  int32_t ph, pw;
  uint32_t dh, dw;
  uint32_t Ho, Wo;
  uint32_t c0, C_total;
  uint32_t Cout, cout0;
  uint32_t activation, groups;
};

Groups grid(Context& ctx, uint64_t invocations) { return spread_groups(ctx.device().info(), invocations); }

}  // namespace

void fold_batch_norm(std::vector<float>& weights, std::vector<float>& bias, uint32_t cout,
                     std::span<const float> gamma, std::span<const float> beta, std::span<const float> mean,
                     std::span<const float> var, float eps) {
  if (gamma.size() != cout || beta.size() != cout || mean.size() != cout || var.size() != cout)
    throw Error("fold_batch_norm: batch-norm parameters do not match the output channels");
  if (bias.empty()) bias.assign(cout, 0.f);
  const std::size_t per_channel = weights.size() / cout;
  for (uint32_t o = 0; o < cout; ++o) {
    // In double: some running variances are tiny and the scale large.
    const double scale = double(gamma[o]) / std::sqrt(double(var[o]) + eps);
    for (std::size_t i = 0; i < per_channel; ++i) weights[o * per_channel + i] = float(weights[o * per_channel + i] * scale);
    bias[o] = float(beta[o] + (double(bias[o]) - mean[o]) * scale);
  }
}

Conv2d::Conv2d(Context& ctx, const Gemm& gemm, Conv2dShape s, std::span<const float> weights,
               std::span<const float> bias, Activation activation, std::span<const float> prelu_slopes)
    : ctx_(ctx), gemm_(gemm), shape_(s), activation_(activation), weights_(ctx, 4), bias_(ctx, 4), slopes_(ctx, 4) {
  if (s.groups == 0 || s.cin % s.groups || s.cout % s.groups) throw Error("Conv2d: channels not divisible by groups");
  if (s.kh == 0 || s.kw == 0 || s.sh == 0 || s.sw == 0 || s.dh == 0 || s.dw == 0) throw Error("Conv2d: zero kernel, stride or dilation");
  if (weights.size() != std::size_t(s.cout) * (s.cin / s.groups) * s.kh * s.kw) throw Error("Conv2d: weight count does not match the shape");
  if (!bias.empty() && bias.size() != s.cout) throw Error("Conv2d: bias count does not match the output channels");
  if (activation == Activation::prelu) {
    if (s.groups != 1) throw Error("Conv2d: a fused PReLU needs the GEMM path (groups = 1); record_prelu runs it alone");
    if (prelu_slopes.size() != s.cout) throw Error("Conv2d: PReLU needs one slope per output channel");
    slopes_ = Tensor::from<float>(ctx, prelu_slopes);
  } else if (!prelu_slopes.empty()) {
    throw Error("Conv2d: PReLU slopes given for another activation");
  }
  // The GEMM of an unfolded convolution takes K = Cin*kh*kw rounded up to a
  // multiple of 4 (zero weights, and zero rows of the unfolded input, past
  // K): then lavapipe's `quads` GEMM, which fetches rows in quads, takes it
  // (a 3x3 RGB stem has K = 27).
  const uint32_t k = s.cin / s.groups * s.kh * s.kw;
  unfolded_rows_ = direct() || pointwise() ? k : (k + 3) / 4 * 4;
  if (unfolded_rows_ == k) {
    weights_ = Tensor::from<float>(ctx, weights);
  } else {
    std::vector<float> padded(std::size_t(s.cout) * unfolded_rows_, 0.f);
    for (uint32_t o = 0; o < s.cout; ++o)
      std::copy_n(weights.begin() + std::size_t(o) * k, k, padded.begin() + std::size_t(o) * unfolded_rows_);
    weights_ = Tensor::from<float>(ctx, padded);
  }
  std::vector<float> b(bias.begin(), bias.end());
  if (b.empty()) b.assign(s.cout, 0.f);
  bias_ = Tensor::from<float>(ctx, b);
}

bool Conv2d::pointwise() const {
  const Conv2dShape& s = shape_;
  return s.kh == 1 && s.kw == 1 && s.sh == 1 && s.sw == 1 && s.pad_h() == 0 && s.pad_w() == 0;
}

std::size_t Conv2d::scratch_floats(uint32_t n, uint32_t h, uint32_t w) const {
  if (direct() || pointwise()) return 0;
  return std::size_t(unfolded_rows_) * n * shape_.out_h(h) * shape_.out_w(w);
}

void Conv2d::record(Sequence& seq, const Tensor& input, const Tensor& output, uint32_t n, uint32_t h, uint32_t w,
                    const Tensor* scratch, const Tensor* residual) const {
  const Conv2dShape& s = shape_;
  if (h + s.pad_h() < s.dh * (s.kh - 1) + 1 || w + s.pad_w() < s.dw * (s.kw - 1) + 1)
    throw Error("Conv2d: input smaller than the kernel");
  const uint32_t ho = s.out_h(h), wo = s.out_w(w);
  if (input.bytes() < std::size_t(s.cin) * n * h * w * 4 || output.bytes() < std::size_t(s.cout) * n * ho * wo * 4)
    throw Error("Conv2d: tensor smaller than the activation");
  ConvPush push{s.cin / s.groups, n, h, w, s.kh, s.kw, s.sh, s.sw, int32_t(s.ph), int32_t(s.pw), s.dh, s.dw, ho, wo,
                0, s.cin, s.cout, 0, uint32_t(activation_), s.groups};
  if (direct() && s.groups == s.cin) {
    if (residual) throw Error("Conv2d: a fused residual needs the GEMM path (groups = 1)");
    const uint32_t max_z = ctx_.device().info().max_workgroup_count[2];
    if (uint64_t(s.cout) * n <= max_z && s.sw <= 4 && s.dw <= 4 && s.kw <= 7) {
      if (w % 4 == 0 && wo % 4 == 0) {
        // Rows a multiple of 4 wide (in and out): texels of four pixels, runs of 8.
        const uint64_t runs = uint64_t((wo + 7) / 8) * ho;
        const uint32_t lead = (4 - s.pw % 4) % 4;
        seq.dispatch(ctx_.kernel(shaders::id::conv_depthwise_row_quads),
                     {texels(input, 4), texels(weights_), texels(bias_), out(output)}, push,
                     {uint32_t((runs + 63) / 64), 1, s.cout * n}, {s.kh, s.kw, s.sw, s.dw, lead, uint32_t(activation_)});
      } else {
        // Other widths: runs of outputs along the rows (8 at stride 1, 4 at larger strides).
        const uint32_t run = s.sw == 1 ? 8 : 4;
        const uint64_t runs = uint64_t((wo + run - 1) / run) * ho;
        seq.dispatch(ctx_.kernel(shaders::id::conv_depthwise), {texels(input), texels(weights_), texels(bias_), out(output)},
                     push, {uint32_t((runs + 63) / 64), 1, s.cout * n}, {s.kh, s.kw, run, s.sw, s.dw});
      }
      return;
    }
  }
  if (direct()) {
    if (residual) throw Error("Conv2d: a fused residual needs the GEMM path (groups = 1)");
    seq.dispatch(ctx_.kernel(shaders::id::conv_direct), {in(input), in(weights_), in(bias_), out(output)}, push,
                 grid(ctx_, uint64_t(s.cout) * n * ho * wo));
    return;
  }
  const uint32_t K = unfolded_rows_, columns = n * ho * wo;
  const Tensor* b = &input;
  if (!pointwise()) {
    if (!scratch || scratch->bytes() < scratch_floats(n, h, w) * 4) throw Error("Conv2d: scratch tensor too small");
    // The rows past Cin*kh*kw: zeros (a pooled scratch may hold NaNs, and 0 * NaN is not 0).
    const uint32_t unfolded = s.cin * s.kh * s.kw;
    if (K != unfolded) seq.fill(*scratch, 0, std::size_t(unfolded) * columns * 4, std::size_t(K - unfolded) * columns * 4);
    seq.dispatch(ctx_.kernel(shaders::id::im2col), {in(input), out(*scratch)}, push, grid(ctx_, columns));
    b = scratch;
  }
  gemm_.record(seq, weights_, *b, &bias_, output, {s.cout, columns, K}, BiasMode::per_row, activation_, residual,
               activation_ == Activation::prelu ? &slopes_ : nullptr);
}

void record_pool2d(Context& ctx, Sequence& seq, const Tensor& input, const Tensor& output, uint32_t c, uint32_t n,
                   uint32_t h, uint32_t w, const Pool2dShape& s) {
  if (h + s.pad_h() < s.kh || w + s.pad_w() < s.kw) throw Error("pooling: input smaller than the window");
  const uint32_t ho = s.out_h(h), wo = s.out_w(w);
  if (input.bytes() < std::size_t(c) * n * h * w * 4 || output.bytes() < std::size_t(c) * n * ho * wo * 4)
    throw Error("pooling: tensor smaller than the activation");
  ConvPush push{c, n, h, w, s.kh, s.kw, s.sh, s.sw, int32_t(s.ph), int32_t(s.pw), 1, 1, ho, wo, 0, c, c, 0, 0, 1};
  seq.dispatch(ctx.kernel(shaders::id::pool2d), {in(input), out(output)}, push, grid(ctx, uint64_t(c) * n * ho * wo),
               {uint32_t(s.mode)});
}

}  // namespace vkm
