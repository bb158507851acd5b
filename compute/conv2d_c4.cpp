#include "compute/conv2d_c4.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <numeric>
#include <optional>
#include <sstream>

#include "compute/context.hpp"
#include "compute/device.hpp"
#include "compute/error.hpp"
#include "compute/quotient.hpp"
#include "compute/sequence.hpp"
#include "shaders/shader_ids.hpp"

namespace vkm {
namespace {

// Matches shaders/conv_c4.comp.
struct ConvC4Push {
  uint32_t Cin4, N, H, W;
  uint32_t kh, kw, sh, sw;
  int32_t ph, pw;
  uint32_t dh, dw;
  uint32_t Ho, Wo, Cout;
};

// Matches shaders/pool2d_c4.comp.
struct PoolC4Push {
  uint32_t C4, N, H, W;
  uint32_t kh, kw, sh, sw;
  int32_t ph, pw;
  uint32_t Ho, Wo, plain_output;
};

struct LayoutPush {
  uint32_t C, columns;
};

uint32_t ceil_div(uint64_t a, uint64_t b) { return uint32_t((a + b - 1) / b); }

// A whole number in [lo, hi] written alone (no sign, no trailing text), or nothing.
std::optional<uint32_t> whole_number(const std::string& text, uint32_t lo, uint32_t hi) {
  if (text.empty() || !std::isdigit(static_cast<unsigned char>(text[0]))) return std::nullopt;
  try {
    std::size_t used = 0;
    const unsigned long x = std::stoul(text, &used);
    if (used != text.size() || x < lo || x > hi) return std::nullopt;
    return uint32_t(x);
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

Groups grid(Context& ctx, uint64_t invocations) { return spread_groups(ctx.device().info(), invocations); }

void need(const Tensor& t, uint64_t floats, const std::string& what) {
  if (t.bytes() < floats * 4) throw Error(what + " is smaller than the activation");
}

}  // namespace

bool runs_channel_quads(const DeviceInfo& device, const char* override_variable) {
  if (const char* env = std::getenv(override_variable)) {
    const std::string name = env;
    if (name == "plain") return false;
    if (name == "c4") return device.runs_shuffle_kernels();
    throw Error(std::string(override_variable) + " must be plain or c4, not '" + name + "'");
  }
  return device.kind == DeviceKind::cpu && device.runs_shuffle_kernels();
}

ConvC4Tile ConvC4Tile::for_device(const DeviceInfo& device) {
  ConvC4Tile t;
  if (const char* env = std::getenv("VKMOCAP_CONV_C4")) {
    t = parse(env);
  } else {
    // 32 accumulators per lane (R*S*TN) measured best on llvmpipe at 8 lanes
    // (more made LLVM keep the tile in memory, 10x slower); at 16 lanes
    // 16:1:2, 16:2:2 and 16:1:3 are within the noise (bench/README.md).
    t.s = device.subgroup_size;
    t.tn = 2;
    t.r = std::max(1u, 16u / t.s);
  }
  if (const char* env = std::getenv("VKMOCAP_CONV_C4_PIXELS")) {
    const std::optional<uint32_t> pixels = whole_number(env, 0, 64);
    if (!pixels) throw Error(std::string("bad VKMOCAP_CONV_C4_PIXELS '") + env + "' (want pixels per tile, 0 to 64)");
    t.p = *pixels;
  }
  return t;
}

uint32_t ConvC4Tile::channel_lane_pixels(uint64_t columns, uint32_t cout) const {
  if (p != kAutoPixels) return p;
  // Compare the work both kernels do with their padding. Channel-lane tiles
  // of 12 to 16 pixels: one input fetch per lane at 16 lanes, at most 64
  // accumulators, and below 12 the weight fetches (four per lane and quad)
  // dominate (49 pixels as 7 tiles of 7 measured slower than conv_c4).
  auto padded = [](uint64_t n, uint64_t tile) { return uint64_t(ceil_div(n, tile)) * tile; };
  const uint64_t conv_c4_work = padded(cout, s * r) * padded(columns, s * tn);
  uint32_t best = 0;
  uint64_t best_work = conv_c4_work;
  for (uint32_t pixels = 16; pixels >= 12; --pixels) {
    const uint64_t work = padded(cout, channel_lane_channels()) * padded(columns, pixels);
    if (work < best_work) best = pixels, best_work = work;
  }
  return best;
}

ConvC4Tile ConvC4Tile::parse(const std::string& text) {
  std::vector<uint32_t> v;
  std::stringstream ss(text);
  for (std::string part; std::getline(ss, part, ':');) {
    const std::optional<uint32_t> x = whole_number(part, 1, 64);
    if (!x) {
      v.clear();
      break;
    }
    v.push_back(*x);
  }
  if (v.size() != 3 || v[0] % 4 != 0) throw Error("bad C4 convolution tile '" + text + "' (want S:R:TN, S a multiple of 4)");
  return {v[0], v[1], v[2]};
}

std::string ConvC4Tile::describe() const {
  std::ostringstream s;
  s << this->s << ":" << r << ":" << tn;
  if (p != kAutoPixels) s << " p=" << p;
  return s.str();
}

std::vector<float> pack_conv_c4_weights(std::span<const float> weights, const Conv2dShape& sh, uint32_t s,
                                        uint32_t tile_channels) {
  const uint32_t cin4 = (sh.cin + 3) / 4, taps = sh.kh * sh.kw, quads = taps * cin4;
  const uint32_t blocks = ceil_div(sh.cout, tile_channels) * (tile_channels / s);
  std::vector<float> packed(std::size_t(blocks) * s * quads * 4, 0.f);
  for (uint32_t m = 0; m < sh.cout; ++m)
    for (uint32_t c = 0; c < sh.cin; ++c)
      for (uint32_t tap = 0; tap < taps; ++tap) {
        const uint32_t q = tap * cin4 + c / 4;
        const std::size_t texel = std::size_t(m / s) * quads * s + std::size_t(q) * s + m % s;
        packed[texel * 4 + c % 4] = weights[(std::size_t(m) * sh.cin + c) * taps + tap];
      }
  return packed;
}

Conv2dC4::Conv2dC4(Context& ctx, Conv2dShape s, std::span<const float> weights, std::span<const float> bias,
                   Activation activation, ConvC4Tile tile, std::span<const float> prelu_slopes)
    : ctx_(ctx), shape_(s), activation_(activation), tile_(tile), weights_(ctx, 4), bias_(ctx, 4), slopes_(ctx, 16),
      no_residual_(ctx, 16) {
  if (s.groups != 1) throw Error("Conv2dC4: grouped convolutions are not supported");
  if ((activation == Activation::prelu) != !prelu_slopes.empty() ||
      (!prelu_slopes.empty() && prelu_slopes.size() != s.cout))
    throw Error("Conv2dC4: PReLU takes one slope per output channel, and only PReLU takes slopes");
  if (s.cout % 4 != 0) throw Error("Conv2dC4: output channels must be a multiple of 4");
  if (s.kh == 0 || s.kw == 0 || s.sh == 0 || s.sw == 0 || s.dh == 0 || s.dw == 0)
    throw Error("Conv2dC4: zero kernel, stride or dilation");
  if (weights.size() != std::size_t(s.cout) * s.cin * s.kh * s.kw) throw Error("Conv2dC4: weight count does not match the shape");
  if (!bias.empty() && bias.size() != s.cout) throw Error("Conv2dC4: bias count does not match the output channels");
  if (tile.r * tile.s % 4 != 0) throw Error("Conv2dC4: a tile's channels must be a multiple of 4");
  // Both kernels read whole tiles of weights and bias: zeros past cout up to
  // the wider tile's end.
  const uint32_t tile_channels = tile.s * std::lcm(tile.r, 4u);
  weights_ = Tensor::from<float>(ctx, pack_conv_c4_weights(weights, s, tile.s, tile_channels));
  std::vector<float> b(std::size_t(ceil_div(s.cout, tile_channels)) * tile_channels, 0.f);
  std::copy(bias.begin(), bias.end(), b.begin());
  bias_ = Tensor::from<float>(ctx, b);
  if (!prelu_slopes.empty()) {
    std::vector<float> slopes(s.cout, 0.f);
    std::copy(prelu_slopes.begin(), prelu_slopes.end(), slopes.begin());
    slopes_ = Tensor::from<float>(ctx, slopes);
  }
}

void Conv2dC4::record(Sequence& seq, const Tensor& input, const Tensor& output, uint32_t n, uint32_t h, uint32_t w,
                      const Tensor* residual) const {
  const Conv2dShape& s = shape_;
  if (h + s.pad_h() < s.dh * (s.kh - 1) + 1 || w + s.pad_w() < s.dw * (s.kw - 1) + 1)
    throw Error("Conv2dC4: input smaller than the kernel");
  const uint32_t ho = s.out_h(h), wo = s.out_w(w);
  const uint64_t columns = uint64_t(n) * ho * wo;
  // The kernels find a pixel's coordinates with float divisions (shaders/quotient.glsl).
  if (columns >= kFloatQuotientLimit) throw Error("Conv2dC4: more than 2^22 output pixels");
  need(input, uint64_t(input_quads()) * 4 * n * h * w, "Conv2dC4: input");
  need(output, uint64_t(s.cout) * columns, "Conv2dC4: output");
  if (residual) need(*residual, uint64_t(s.cout) * columns, "Conv2dC4: residual");
  ConvC4Push push{input_quads(), n, h, w, s.kh, s.kw, s.sh, s.sw, int32_t(s.ph), int32_t(s.pw), s.dh, s.dw, ho, wo,
                  s.cout};
  const Tensor& res = residual ? *residual : no_residual_;
  if (const uint32_t pixels = tile_.channel_lane_pixels(columns, s.cout)) {
    const Groups groups{ceil_div(s.cout, tile_.channel_lane_channels()), ceil_div(columns, pixels), 1};
    seq.dispatch(ctx_.kernel(shaders::id::conv_c4_channel_lanes),
                 {texels(input, 4), texels(weights_, 4), texels(bias_, 4), out(output), texels(res, 4), texels(slopes_, 4)}, push, groups,
                 {tile_.s, pixels, uint32_t(activation_), residual ? 1u : 0u});
    return;
  }
  const Groups groups{ceil_div(s.cout, tile_.s * tile_.r), ceil_div(columns, tile_.s * tile_.tn), 1};
  seq.dispatch(ctx_.kernel(shaders::id::conv_c4),
               {texels(input, 4), texels(weights_, 4), texels(bias_, 4), out(output), texels(res, 4), texels(slopes_, 4)}, push,
               groups, {tile_.s, tile_.r, tile_.tn, input_quads() <= 2 ? 1u : 0u, uint32_t(activation_), residual ? 1u : 0u});
}

void record_to_c4(Context& ctx, Sequence& seq, const Tensor& in, const Tensor& out, uint32_t c, uint32_t columns) {
  need(in, uint64_t(c) * columns, "to_c4: input");
  need(out, uint64_t(c + 3) / 4 * 4 * columns, "to_c4: output");
  seq.dispatch(ctx.kernel(shaders::id::to_c4), {vkm::in(in), vkm::out(out)}, LayoutPush{c, columns},
               grid(ctx, uint64_t(c + 3) / 4 * columns));
}

void record_from_c4(Context& ctx, Sequence& seq, const Tensor& in, const Tensor& out, uint32_t c, uint32_t columns) {
  need(in, uint64_t(c + 3) / 4 * 4 * columns, "from_c4: input");
  need(out, uint64_t(c) * columns, "from_c4: output");
  seq.dispatch(ctx.kernel(shaders::id::from_c4), {texels(in, 4), vkm::out(out)}, LayoutPush{c, columns},
               grid(ctx, uint64_t(c + 3) / 4 * columns));
}

void record_pool2d_c4(Context& ctx, Sequence& seq, const Tensor& input, const Tensor& output, uint32_t c, uint32_t n,
                      uint32_t h, uint32_t w, const Pool2dShape& s, bool plain_output) {
  if (c % 4 != 0) throw Error("pooling (C4): channels must be a multiple of 4");
  if (h + s.pad_h() < s.kh || w + s.pad_w() < s.kw) throw Error("pooling: input smaller than the window");
  const uint32_t ho = s.out_h(h), wo = s.out_w(w);
  need(input, uint64_t(c) * n * h * w, "pooling (C4): input");
  need(output, uint64_t(c) * n * ho * wo, "pooling (C4): output");
  PoolC4Push push{c / 4, n, h, w, s.kh, s.kw, s.sh, s.sw, int32_t(s.ph), int32_t(s.pw), ho, wo, plain_output ? 1u : 0u};
  seq.dispatch(ctx.kernel(shaders::id::pool2d_c4), {texels(input, 4), out(output), out(output)}, push,
               grid(ctx, uint64_t(c / 4) * n * ho * wo), {uint32_t(s.mode)});
}

}  // namespace vkm
