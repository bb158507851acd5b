#include "compute/conv_depthwise_c4.hpp"

#include <algorithm>

#include "compute/context.hpp"
#include "compute/device.hpp"
#include "compute/error.hpp"
#include "compute/quotient.hpp"
#include "compute/sequence.hpp"
#include "shaders/shader_ids.hpp"

namespace vkm {
namespace {

// Matches shaders/conv_depthwise_c4.comp.
struct DepthwiseC4Push {
  uint32_t C4, N, H, W, Ho, Wo;
  uint32_t sh, dh;
  int32_t ph, pw;
};

// [c] -> four floats per quad, zeros past c.
std::vector<float> per_quad(std::span<const float> v, uint32_t channels) {
  std::vector<float> out(std::size_t((channels + 3) / 4) * 4, 0.f);
  std::copy(v.begin(), v.end(), out.begin());
  return out;
}

}  // namespace

std::vector<float> pack_depthwise_c4_weights(std::span<const float> weights, uint32_t channels, uint32_t taps) {
  std::vector<float> packed(std::size_t((channels + 3) / 4) * taps * 4, 0.f);
  for (uint32_t c = 0; c < channels; ++c)
    for (uint32_t tap = 0; tap < taps; ++tap)
      packed[(std::size_t(c / 4) * taps + tap) * 4 + c % 4] = weights[std::size_t(c) * taps + tap];
  return packed;
}

DepthwiseConvC4::DepthwiseConvC4(Context& ctx, Conv2dShape s, std::span<const float> weights,
                                 std::span<const float> bias, Activation activation,
                                 std::span<const float> prelu_slopes, uint32_t run)
    : ctx_(ctx), shape_(s), activation_(activation), run_(run), weights_(ctx, 16), bias_(ctx, 16), slopes_(ctx, 16) {
  if (s.cin == 0 || s.groups != s.cin || s.cout != s.cin)
    throw Error("DepthwiseConvC4: needs one group per channel and as many outputs as inputs");
  if (s.kh == 0 || s.kw == 0 || s.sh == 0 || s.sw == 0 || s.dh == 0 || s.dw == 0)
    throw Error("DepthwiseConvC4: zero kernel, stride or dilation");
  if (s.kw > 9 || s.sw > 4 || s.dw > 4) throw Error("DepthwiseConvC4: kernel wider than 9, or a stride or dilation above 4");
  if (run == 0 || run > 8) throw Error("DepthwiseConvC4: a run is 1 to 8 outputs");
  if (activation == Activation::sigmoid && s.cin % 4 != 0)
    throw Error("DepthwiseConvC4: sigmoid would make the padding channels of a partial quad 0.5");
  const uint32_t taps = s.kh * s.kw;
  if (weights.size() != std::size_t(s.cin) * taps) throw Error("DepthwiseConvC4: weight count does not match the shape");
  if (!bias.empty() && bias.size() != s.cin) throw Error("DepthwiseConvC4: bias count does not match the channels");
  if ((activation == Activation::prelu) != !prelu_slopes.empty() ||
      (!prelu_slopes.empty() && prelu_slopes.size() != s.cin))
    throw Error("DepthwiseConvC4: PReLU takes one slope per channel, and only PReLU takes slopes");
  weights_ = Tensor::from<float>(ctx, pack_depthwise_c4_weights(weights, s.cin, taps));
  bias_ = Tensor::from<float>(ctx, per_quad(bias, s.cin));
  slopes_ = Tensor::from<float>(ctx, per_quad(prelu_slopes, s.cin));
}

void DepthwiseConvC4::record(Sequence& seq, const Tensor& input, const Tensor& output, uint32_t n, uint32_t h,
                             uint32_t w) const {
  const Conv2dShape& s = shape_;
  if (h + s.pad_h() < s.dh * (s.kh - 1) + 1 || w + s.pad_w() < s.dw * (s.kw - 1) + 1)
    throw Error("DepthwiseConvC4: input smaller than the kernel");
  const uint32_t ho = s.out_h(h), wo = s.out_w(w);
  if (n == 0) throw Error("DepthwiseConvC4: empty batch");
  const uint64_t runs = uint64_t((wo + run_ - 1) / run_) * ho * quads() * n;
  // The kernel splits its index with float divisions (shaders/quotient.glsl).
  if (runs >= kFloatQuotientLimit) throw Error("DepthwiseConvC4: more than 2^22 runs of outputs");
  if (input.bytes() < uint64_t(quads()) * 16 * n * h * w || output.bytes() < uint64_t(quads()) * 16 * n * ho * wo)
    throw Error("DepthwiseConvC4: tensor smaller than the activation");

  const DepthwiseC4Push push{quads(), n, h, w, ho, wo, s.sh, s.dh, int32_t(s.ph), int32_t(s.pw)};
  seq.dispatch(ctx_.kernel(shaders::id::conv_depthwise_c4),
               {texels(input, 4), texels(weights_, 4), texels(bias_, 4), out(output), texels(slopes_, 4)}, push,
               spread_groups(ctx_.device().info(), runs), {s.kh, s.kw, s.sw, s.dw, run_, uint32_t(activation_)});
}

}  // namespace vkm
