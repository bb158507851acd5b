// Convolution and pooling kernels against a direct CPU reference on random
// inputs of awkward sizes (odd, strided, padded, dilated, grouped, depthwise).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "compute/conv2d.hpp"
#include "compute/conv2d_c4.hpp"
#include "compute/conv_depthwise_c4.hpp"
#include "compute/device.hpp"
#include "compute/error.hpp"
#include "compute/sequence.hpp"
#include "tests/vulkan_test.hpp"

namespace vkm {
namespace {

// x, y in [C][N][H][W]; w [cout][cin/groups][kh][kw].
std::vector<float> conv_reference(const std::vector<float>& x, const std::vector<float>& wt,
                                  const std::vector<float>& b, const Conv2dShape& s, uint32_t n, uint32_t h,
                                  uint32_t w, Activation act) {
  const uint32_t ho = s.out_h(h), wo = s.out_w(w), cg = s.cin / s.groups, og = s.cout / s.groups;
  std::vector<float> y(std::size_t(s.cout) * n * ho * wo);
  for (uint32_t o = 0; o < s.cout; ++o)
    for (uint32_t i = 0; i < n; ++i)
      for (uint32_t oy = 0; oy < ho; ++oy)
        for (uint32_t ox = 0; ox < wo; ++ox) {
          double sum = b.empty() ? 0 : b[o];
          const uint32_t g = o / og;
          for (uint32_t c = 0; c < cg; ++c)
            for (uint32_t ky = 0; ky < s.kh; ++ky)
              for (uint32_t kx = 0; kx < s.kw; ++kx) {
                int iy = int(oy * s.sh + ky * s.dh) - int(s.ph), ix = int(ox * s.sw + kx * s.dw) - int(s.pw);
                if (iy < 0 || ix < 0 || iy >= int(h) || ix >= int(w)) continue;
                sum += double(wt[((o * cg + c) * s.kh + ky) * s.kw + kx]) *
                       x[(((g * cg + c) * n + i) * h + iy) * w + ix];
              }
          if (act == Activation::relu) sum = std::max(sum, 0.0);
          if (act == Activation::relu6) sum = std::clamp(sum, 0.0, 6.0);
          y[((o * n + i) * ho + oy) * wo + ox] = float(sum);
        }
  return y;
}

struct ConvCase {
  Conv2dShape shape;
  uint32_t n, h, w;
  Activation act;
};

class ConvTest : public test::VulkanTest, public ::testing::WithParamInterface<ConvCase> {};
class ConvPReluTest : public test::VulkanTest {};

TEST_P(ConvTest, MatchesTheCpuReference) {
  const ConvCase c = GetParam();
  const Conv2dShape& s = c.shape;
  std::vector<float> x = test::random_floats(std::size_t(s.cin) * c.n * c.h * c.w, 11);
  std::vector<float> wt = test::random_floats(std::size_t(s.cout) * (s.cin / s.groups) * s.kh * s.kw, 12);
  std::vector<float> b = test::random_floats(s.cout, 13);
  Gemm gemm(ctx());
  Conv2d conv(ctx(), gemm, s, wt, b, c.act);
  Tensor tx = Tensor::from<float>(ctx(), x);
  Tensor ty = Tensor::of<float>(ctx(), std::size_t(s.cout) * c.n * s.out_h(c.h) * s.out_w(c.w));
  Tensor scratch = Tensor::of<float>(ctx(), std::max<std::size_t>(conv.scratch_floats(c.n, c.h, c.w), 1));
  Sequence seq(ctx());
  conv.record(seq, tx, ty, c.n, c.h, c.w, &scratch);
  seq.submit();
  std::vector<float> got = ty.download<float>(), want = conv_reference(x, wt, b, s, c.n, c.h, c.w, c.act);
  ASSERT_EQ(got.size(), want.size());
  const float tol = 1e-5f * std::sqrt(float(s.cin / s.groups * s.kh * s.kw)) + 1e-6f;
  for (std::size_t i = 0; i < got.size(); ++i) ASSERT_NEAR(got[i], want[i], tol) << i;
}

Conv2dShape conv(uint32_t cin, uint32_t cout, uint32_t k, uint32_t stride, uint32_t pad, uint32_t dil = 1,
                 uint32_t groups = 1) {
  return {cin, cout, k, k, stride, stride, pad, pad, dil, dil, groups};
}

// TFLite's SAME padding: the odd pixel goes to the bottom and right.
Conv2dShape same_padded(Conv2dShape s, int32_t bottom, int32_t right) {
  s.pb = bottom, s.pr = right;
  return s;
}

INSTANTIATE_TEST_SUITE_P(
    AwkwardShapes, ConvTest,
    ::testing::Values(ConvCase{conv(3, 5, 3, 2, 1), 2, 13, 11, Activation::relu},
                      ConvCase{conv(7, 4, 1, 1, 0), 3, 9, 5, Activation::none},      // pointwise: GEMM on the input
                      ConvCase{conv(6, 10, 1, 2, 0), 2, 9, 9, Activation::relu},     // strided projection shortcut
                      ConvCase{conv(3, 8, 7, 2, 3), 1, 23, 19, Activation::relu},    // ResNet stem shape
                      ConvCase{conv(4, 6, 3, 1, 2, 2), 2, 10, 12, Activation::relu6}, // dilated
                      ConvCase{conv(6, 4, 3, 1, 1, 1, 2), 2, 7, 8, Activation::none}, // two groups
                      ConvCase{conv(6, 6, 3, 2, 1, 1, 6), 2, 11, 9, Activation::relu6},  // depthwise
                      ConvCase{conv(5, 3, 2, 3, 0), 1, 8, 7, Activation::none},     // even kernel, stride 3
                      ConvCase{same_padded(conv(5, 7, 3, 2, 0), 1, 1), 1, 12, 10, Activation::relu},       // SAME, even input
                      ConvCase{same_padded(conv(6, 6, 5, 2, 1, 1, 6), 2, 2), 1, 14, 9, Activation::none},  // depthwise 5x5 SAME
                      ConvCase{conv(5, 5, 3, 1, 1, 1, 5), 2, 9, 19, Activation::relu},     // depthwise stride 1, runs of 8
                      ConvCase{conv(4, 8, 3, 1, 2, 2, 4), 1, 11, 13, Activation::none},    // depthwise x2, dilated
                      ConvCase{conv(3, 3, 7, 3, 3, 1, 3), 1, 17, 23, Activation::relu6},  // depthwise 7x7 stride 3
                      // Depthwise on rows a multiple of 4 wide (in and out): texels of four pixels.
                      ConvCase{conv(5, 5, 3, 1, 1, 1, 5), 2, 9, 20, Activation::relu6},    // 3x3, runs of 8 and a half run
                      ConvCase{same_padded(conv(6, 6, 5, 2, 2, 1, 6), 1, 1), 1, 11, 24, Activation::relu},  // 5x5 stride 2
                      ConvCase{same_padded(conv(4, 4, 3, 2, 0, 1, 4), 1, 1), 2, 8, 16, Activation::none},  // pad after only
                      ConvCase{conv(3, 6, 3, 1, 3, 3, 3), 1, 10, 12, Activation::relu},    // multiplier 2, dilated, pw 3
                      ConvCase{conv(4, 4, 7, 1, 3, 1, 4), 1, 13, 8, Activation::none}));  // 7x7, pw 3

// PReLU fused into the GEMM path's epilogue (im2col and pointwise), one slope
// per output channel; the paths without it refuse it.
TEST_F(ConvPReluTest, SlopesApplyPerOutputChannel) {
  Gemm gemm(ctx());
  for (const Conv2dShape s : {conv(5, 7, 3, 2, 1), conv(6, 9, 1, 1, 0)}) {
    const uint32_t n = 2, h = 11, w = 9;
    std::vector<float> x = test::random_floats(std::size_t(s.cin) * n * h * w, 51);
    std::vector<float> wt = test::random_floats(std::size_t(s.cout) * s.cin * s.kh * s.kw, 52);
    std::vector<float> b = test::random_floats(s.cout, 53), slopes = test::random_floats(s.cout, 54);
    Conv2d c(ctx(), gemm, s, wt, b, Activation::prelu, slopes);
    Tensor tx = Tensor::from<float>(ctx(), x);
    const uint32_t ho = s.out_h(h), wo = s.out_w(w);
    Tensor ty = Tensor::of<float>(ctx(), std::size_t(s.cout) * n * ho * wo);
    Tensor scratch = Tensor::of<float>(ctx(), std::max<std::size_t>(c.scratch_floats(n, h, w), 1));
    Sequence seq(ctx());
    c.record(seq, tx, ty, n, h, w, &scratch);
    seq.submit();
    std::vector<float> got = ty.download<float>(), want = conv_reference(x, wt, b, s, n, h, w, Activation::none);
    for (std::size_t i = 0; i < want.size(); ++i) {
      const uint32_t channel = uint32_t(i / (std::size_t(n) * ho * wo));
      const float e = want[i] < 0 ? want[i] * slopes[channel] : want[i];
      ASSERT_NEAR(got[i], e, 1e-5f * std::sqrt(float(s.cin * s.kh * s.kw)) + 1e-6f) << i;
    }
  }
  const std::vector<float> w6(6 * 9), b6(6), slopes6(6);
  EXPECT_THROW(Conv2d(ctx(), gemm, conv(6, 6, 3, 1, 1, 1, 6), w6, b6, Activation::prelu, slopes6), Error)
      << "depthwise has no PReLU epilogue";
  const std::vector<float> w66(6 * 6 * 9);
  EXPECT_THROW(Conv2d(ctx(), gemm, conv(6, 6, 3, 1, 1), w66, b6, Activation::prelu), Error) << "no slopes";
  EXPECT_THROW(Conv2d(ctx(), gemm, conv(6, 6, 3, 1, 1), w66, b6, Activation::relu, slopes6), Error) << "slopes for ReLU";
}

// The implicit-GEMM convolution on channel quads: the input goes through
// to_c4, the output back through from_c4, against the same CPU reference, for
// several register tiles (the device's subgroup size, rows R, pixels TN), and
// conv_c4_channel_lanes with P pixels per tile (one input fetch per lane) and
// with 20 (two fetches at 16 lanes, three at 8).
struct ConvC4Case {
  Conv2dShape shape;
  uint32_t n, h, w;
  Activation act;
  uint32_t r, tn, p;
  bool residual;
};

class ConvC4Test : public test::VulkanTest, public ::testing::WithParamInterface<ConvC4Case> {};

TEST_P(ConvC4Test, MatchesTheCpuReference) {
  const ConvC4Case c = GetParam();
  const Conv2dShape& s = c.shape;
  if (!ctx().device().info().runs_shuffle_kernels()) GTEST_SKIP() << "no subgroup shuffles";
  const uint32_t ho = s.out_h(c.h), wo = s.out_w(c.w), columns = c.n * ho * wo;
  std::vector<float> x = test::random_floats(std::size_t(s.cin) * c.n * c.h * c.w, 31);
  std::vector<float> wt = test::random_floats(std::size_t(s.cout) * s.cin * s.kh * s.kw, 32);
  std::vector<float> b = test::random_floats(s.cout, 33);
  std::vector<float> res = test::random_floats(std::size_t(s.cout) * columns, 34);
  // The reference adds the residual before the activation, as the epilogue does.
  std::vector<float> want = conv_reference(x, wt, b, s, c.n, c.h, c.w, Activation::none);
  for (std::size_t i = 0; i < want.size(); ++i) {
    double v = want[i] + (c.residual ? res[i] : 0.f);
    if (c.act == Activation::relu) v = std::max(v, 0.0);
    if (c.act == Activation::relu6) v = std::clamp(v, 0.0, 6.0);
    want[i] = float(v);
  }
  const float tol = 1e-5f * std::sqrt(float(s.cin * s.kh * s.kw)) + 1e-6f;
  Tensor tx = Tensor::from<float>(ctx(), x), tres = Tensor::from<float>(ctx(), res);
  for (uint32_t pixels : {0u, c.p, 20u}) {
    const ConvC4Tile tile{ctx().device().info().subgroup_size, c.r, c.tn, pixels};
    Conv2dC4 conv(ctx(), s, wt, b, c.act, tile);
    Tensor x4 = Tensor::of<float>(ctx(), std::size_t(conv.input_quads()) * 4 * c.n * c.h * c.w);
    Tensor res4 = Tensor::of<float>(ctx(), res.size()), y4 = Tensor::of<float>(ctx(), res.size());
    Tensor ty = Tensor::of<float>(ctx(), res.size());
    Sequence seq(ctx());
    record_to_c4(ctx(), seq, tx, x4, s.cin, c.n * c.h * c.w);
    record_to_c4(ctx(), seq, tres, res4, s.cout, columns);
    conv.record(seq, x4, y4, c.n, c.h, c.w, c.residual ? &res4 : nullptr);
    record_from_c4(ctx(), seq, y4, ty, s.cout, columns);
    seq.submit();
    std::vector<float> got = ty.download<float>();
    for (std::size_t i = 0; i < want.size(); ++i) ASSERT_NEAR(got[i], want[i], tol) << i << " tile " << tile.describe();
  }
}

INSTANTIATE_TEST_SUITE_P(
    AwkwardShapes, ConvC4Test,
    ::testing::Values(ConvC4Case{conv(3, 8, 7, 2, 3), 1, 23, 19, Activation::relu, 1, 2, 7, false},  // stem: RGB padded to RGB0
                      ConvC4Case{conv(8, 12, 1, 1, 0), 3, 9, 5, Activation::none, 1, 2, 13, true},     // pointwise + residual
                      ConvC4Case{conv(12, 20, 1, 2, 0), 2, 9, 9, Activation::relu, 1, 1, 1, false},    // strided projection
                      ConvC4Case{conv(16, 8, 3, 2, 1), 2, 13, 11, Activation::relu, 2, 1, 16, false},  // 3x3 stride 2
                      ConvC4Case{conv(5, 4, 3, 1, 2, 2), 2, 10, 12, Activation::relu6, 1, 3, 5, true}, // dilated, odd cin
                      ConvC4Case{conv(4, 36, 3, 1, 1), 1, 7, 7, Activation::relu, 2, 2, 12, true},     // rows past cout
                      ConvC4Case{conv(13, 4, 2, 3, 0), 1, 8, 7, Activation::none, 1, 4, 3, false},     // even kernel, stride 3
                      ConvC4Case{conv(40, 72, 3, 1, 1), 1, 7, 7, Activation::relu, 1, 2, 13, true}));  // 49 pixels, a partial channel-lane tile

// Which kernel a call takes: conv_c4 where its 32-pixel tiles fit, channel
// lanes with the tile that pads least otherwise (ResNet-50 at batch 1 and 3).
// PReLU in the C4 epilogues and TFLite's SAME padding (the odd pixel after):
// both kernels (conv_c4, and channel lanes at 13 pixels a tile), the
// reference padding only at the top and left and reading zeros past the end.
TEST_F(ConvPReluTest, C4KernelsTakeSlopesAndPaddingAfter) {
  if (!ctx().device().info().runs_shuffle_kernels()) GTEST_SKIP() << "no subgroup shuffles";
  for (const Conv2dShape s : {same_padded(conv(6, 12, 3, 2, 0), 1, 1), same_padded(conv(16, 8, 1, 1, 0), 0, 0),
                              same_padded(conv(5, 4, 5, 2, 1), 2, 2)}) {
    const uint32_t h = 12, w = 14, ho = s.out_h(h), wo = s.out_w(w), columns = ho * wo;
    std::vector<float> x = test::random_floats(std::size_t(s.cin) * h * w, 61);
    std::vector<float> wt = test::random_floats(std::size_t(s.cout) * s.cin * s.kh * s.kw, 62);
    std::vector<float> b = test::random_floats(s.cout, 63), slopes = test::random_floats(s.cout, 64);
    std::vector<float> want = conv_reference(x, wt, b, s, 1, h, w, Activation::none);
    Tensor tx = Tensor::from<float>(ctx(), x);
    for (uint32_t pixels : {0u, 13u}) {
      const ConvC4Tile tile{ctx().device().info().subgroup_size, 16 / ctx().device().info().subgroup_size, 2, pixels};
      Conv2dC4 c(ctx(), s, wt, b, Activation::prelu, tile, slopes);
      Tensor x4 = Tensor::of<float>(ctx(), std::size_t(c.input_quads()) * 4 * h * w);
      Tensor y4 = Tensor::of<float>(ctx(), want.size()), ty = Tensor::of<float>(ctx(), want.size());
      Sequence seq(ctx());
      record_to_c4(ctx(), seq, tx, x4, s.cin, h * w);
      c.record(seq, x4, y4, 1, h, w);
      record_from_c4(ctx(), seq, y4, ty, s.cout, columns);
      seq.submit();
      std::vector<float> got = ty.download<float>();
      for (std::size_t i = 0; i < want.size(); ++i) {
        const float e = want[i] < 0 ? want[i] * slopes[i / columns] : want[i];
        ASSERT_NEAR(got[i], e, 1e-5f * std::sqrt(float(s.cin * s.kh * s.kw)) + 1e-6f) << i << " pixels " << pixels;
      }
    }
  }
  const std::vector<float> w44(4 * 4), b4(4), slopes4(4);
  const ConvC4Tile tile = ConvC4Tile::for_device(ctx().device().info());
  EXPECT_THROW(Conv2dC4(ctx(), conv(4, 4, 1, 1, 0), w44, b4, Activation::prelu, tile), Error) << "no slopes";
  EXPECT_THROW(Conv2dC4(ctx(), conv(4, 4, 1, 1, 0), w44, b4, Activation::relu, tile, slopes4), Error) << "slopes for ReLU";
}

// Depthwise convolution on channel quads (DepthwiseConvC4) against the same
// reference: widths that are not a multiple of 4 (14, 7, 5), SAME padding
// after, strides, dilation, channel counts with a partial quad (its padding
// channels stay zero), every epilogue, runs of 1 to 8 outputs, and batches
// (the images of a quad's plane must not read each other's rows).
struct DepthwiseConvC4Case {
  Conv2dShape shape;
  uint32_t h, w;
  Activation act;
  uint32_t run;
  uint32_t n = 1;
};

class DepthwiseConvC4Test : public test::VulkanTest, public ::testing::WithParamInterface<DepthwiseConvC4Case> {};

TEST_P(DepthwiseConvC4Test, MatchesTheCpuReference) {
  const DepthwiseConvC4Case c = GetParam();
  const Conv2dShape& s = c.shape;
  const uint32_t ho = s.out_h(c.h), wo = s.out_w(c.w), quads = (s.cin + 3) / 4;
  const uint32_t hw = c.n * c.h * c.w, out_hw = c.n * ho * wo;  // pixels of the batch, in and out
  std::vector<float> x = test::random_floats(std::size_t(s.cin) * hw, 71);
  std::vector<float> wt = test::random_floats(std::size_t(s.cin) * s.kh * s.kw, 72);
  std::vector<float> b = test::random_floats(s.cin, 73), slopes = test::random_floats(s.cin, 74);
  std::vector<float> want = conv_reference(x, wt, b, s, c.n, c.h, c.w, Activation::none);
  for (std::size_t i = 0; i < want.size(); ++i) {
    double v = want[i];
    if (c.act == Activation::relu) v = std::max(v, 0.0);
    if (c.act == Activation::relu6) v = std::clamp(v, 0.0, 6.0);
    if (c.act == Activation::prelu && v < 0) v *= slopes[i / out_hw];
    want[i] = float(v);
  }
  DepthwiseConvC4 conv(ctx(), s, wt, b, c.act, c.act == Activation::prelu ? std::span<const float>(slopes) : std::span<const float>(),
                       c.run);
  Tensor tx = Tensor::from<float>(ctx(), x);
  Tensor x4 = Tensor::of<float>(ctx(), std::size_t(quads) * 4 * hw);
  Tensor y4 = Tensor::of<float>(ctx(), std::size_t(quads) * 4 * out_hw);
  Tensor ty = Tensor::of<float>(ctx(), std::size_t(quads) * 4 * out_hw);
  Sequence seq(ctx());
  seq.fill(y4, 0x7fc00000u);  // NaN: every output texel must be written
  record_to_c4(ctx(), seq, tx, x4, s.cin, hw);
  conv.record(seq, x4, y4, c.n, c.h, c.w);
  record_from_c4(ctx(), seq, y4, ty, quads * 4, out_hw);
  Tensor channels = Tensor::of<float>(ctx(), want.size() + 1);  // from_c4 drops the padding channels
  seq.fill(channels, 0x7fc00000u);
  record_from_c4(ctx(), seq, y4, channels, s.cin, out_hw);
  seq.submit();
  std::vector<float> got = ty.download<float>(), dropped = channels.download<float>();
  const float tol = 1e-5f * std::sqrt(float(s.kh * s.kw)) + 1e-6f;
  for (std::size_t i = 0; i < want.size(); ++i) ASSERT_NEAR(got[i], want[i], tol) << i;
  for (std::size_t i = 0; i < want.size(); ++i) ASSERT_EQ(dropped[i], got[i]) << i;
  EXPECT_TRUE(std::isnan(dropped[want.size()])) << "from_c4 wrote past its channels";
  // The partial quad's padding channels: zero in, zero out.
  for (std::size_t i = want.size(); i < got.size(); ++i) ASSERT_EQ(got[i], 0.f) << i;
}

INSTANTIATE_TEST_SUITE_P(
    AwkwardShapes, DepthwiseConvC4Test,
    ::testing::Values(DepthwiseConvC4Case{conv(8, 8, 3, 1, 1, 1, 8), 14, 14, Activation::none, 4},   // 14 wide, 3 full runs + a half
                      DepthwiseConvC4Case{conv(6, 6, 3, 1, 1, 1, 6), 7, 7, Activation::relu, 4},     // 7 wide, a partial quad
                      DepthwiseConvC4Case{same_padded(conv(12, 12, 3, 2, 0, 1, 12), 1, 1), 14, 14, Activation::relu6, 4},  // SAME stride 2
                      DepthwiseConvC4Case{same_padded(conv(4, 4, 5, 2, 1, 1, 4), 2, 2), 13, 10, Activation::prelu, 2},   // 5x5 SAME, odd
                      DepthwiseConvC4Case{conv(9, 9, 5, 1, 2, 1, 9), 5, 5, Activation::prelu, 8},    // run past the row
                      DepthwiseConvC4Case{conv(4, 4, 3, 1, 2, 2, 4), 11, 13, Activation::relu, 1},   // dilated, runs of 1
                      DepthwiseConvC4Case{conv(16, 16, 7, 3, 3, 1, 16), 17, 23, Activation::none, 3},  // 7x7 stride 3
                      DepthwiseConvC4Case{conv(3, 3, 1, 1, 0, 1, 3), 6, 9, Activation::relu6, 4},  // 1x1, three channels
                      // 3x5, strides (2, 1), padding (1, 2), dilation (1, 2): height and width apart
                      DepthwiseConvC4Case{Conv2dShape{8, 8, 3, 5, 2, 1, 1, 2, 1, 2, 8}, 11, 13, Activation::none, 4},
                      // batches: 3 images of 7x7 with a partial quad and padding; 2 of 14x14 SAME stride 2 with PReLU
                      DepthwiseConvC4Case{conv(6, 6, 3, 1, 1, 1, 6), 7, 7, Activation::relu, 4, 3},
                      DepthwiseConvC4Case{same_padded(conv(8, 8, 5, 2, 1, 1, 8), 2, 2), 14, 13, Activation::prelu, 4, 2}));

TEST_F(DepthwiseConvC4Test, RefusesWhatItCannotCompute) {
  const std::vector<float> w(4 * 9), b(4), slopes(4);
  EXPECT_THROW(DepthwiseConvC4(ctx(), conv(4, 8, 3, 1, 1, 1, 4), std::vector<float>(8 * 9), b, Activation::none), Error)
      << "depth multiplier 2";
  EXPECT_THROW(DepthwiseConvC4(ctx(), conv(4, 4, 3, 1, 1, 1, 2), w, b, Activation::none), Error) << "two groups";
  EXPECT_THROW(DepthwiseConvC4(ctx(), conv(4, 4, 3, 1, 1, 1, 4), w, b, Activation::prelu), Error) << "no slopes";
  EXPECT_THROW(DepthwiseConvC4(ctx(), conv(4, 4, 3, 1, 1, 1, 4), std::vector<float>(5), b, Activation::none), Error);
  EXPECT_THROW(DepthwiseConvC4(ctx(), conv(4, 4, 3, 1, 1, 1, 4), w, b, Activation::none, {}, 9), Error) << "run of 9";
  DepthwiseConvC4 ok(ctx(), conv(4, 4, 3, 1, 0, 1, 4), w, b, Activation::none);
  Tensor small = Tensor::of<float>(ctx(), 4), big = Tensor::of<float>(ctx(), 4 * 64);
  Sequence seq(ctx());
  EXPECT_THROW(ok.record(seq, small, big, 1, 8, 8), Error) << "input too small";
  EXPECT_THROW(ok.record(seq, big, big, 0, 8, 8), Error) << "an empty batch";
  EXPECT_THROW(ok.record(seq, big, big, 1, 2, 2), Error) << "input smaller than the kernel";
}

TEST(ConvC4TileTest, ChannelLanesTakeThePixelCountsConvC4PadsBadly) {
  const ConvC4Tile tile{16, 1, 2};
  EXPECT_EQ(tile.channel_lane_pixels(112 * 112, 64), 0u);
  EXPECT_EQ(tile.channel_lane_pixels(56 * 56, 256), 0u);
  EXPECT_EQ(tile.channel_lane_pixels(28 * 28, 512), 16u);
  EXPECT_EQ(tile.channel_lane_pixels(14 * 14, 1024), 14u);
  EXPECT_EQ(tile.channel_lane_pixels(7 * 7, 2048), 13u);
  EXPECT_EQ(tile.channel_lane_pixels(3 * 7 * 7, 512), 15u);
  EXPECT_EQ(tile.channel_lane_pixels(14 * 14, 16), 0u) << "a 64-channel tile for 16 channels pads more";
  const ConvC4Tile fixed{16, 1, 2, 9};
  EXPECT_EQ(fixed.channel_lane_pixels(56 * 56, 256), 9u);
}

TEST(ConvC4TileTest, EnvironmentOverridesAreCheckedAndApplied) {
  DeviceInfo device;
  device.subgroup_size = 16;
  ::setenv("VKMOCAP_CONV_C4_PIXELS", "12", 1);
  EXPECT_EQ(ConvC4Tile::for_device(device).p, 12u);
  for (const char* bad : {"x", "65", "-1", "", "12x"}) {
    ::setenv("VKMOCAP_CONV_C4_PIXELS", bad, 1);
    EXPECT_THROW(ConvC4Tile::for_device(device), Error) << bad;
  }
  ::unsetenv("VKMOCAP_CONV_C4_PIXELS");
  EXPECT_EQ(ConvC4Tile::for_device(device).p, ConvC4Tile::kAutoPixels);
  EXPECT_EQ(ConvC4Tile::for_device(device).describe(), "16:1:2");
  EXPECT_EQ(ConvC4Tile::parse("8:2:2").describe(), "8:2:2");
  for (const char* bad : {"8x:1:2", "16:1", "6:1:2", "16:0:2", "16:1:-2"}) EXPECT_THROW(ConvC4Tile::parse(bad), Error) << bad;
}

class PoolTest : public test::VulkanTest {};

TEST_F(PoolTest, MaxAndAverageMatchTheCpuReference) {
  const uint32_t c = 3, n = 2, h = 13, w = 10;
  std::vector<float> x = test::random_floats(std::size_t(c) * n * h * w, 21);
  Tensor tx = Tensor::from<float>(ctx(), x);
  for (Pool2dShape s : {Pool2dShape{3, 3, 2, 2, 1, 1, PoolMode::max}, Pool2dShape{3, 3, 2, 2, 1, 1, PoolMode::average},
                        Pool2dShape{2, 3, 2, 1, 1, 0, PoolMode::average_valid},
                        Pool2dShape{h, w, 1, 1, 0, 0, PoolMode::average}}) {  // global average
    const uint32_t ho = s.out_h(h), wo = s.out_w(w);
    Tensor ty = Tensor::of<float>(ctx(), std::size_t(c) * n * ho * wo);
    Sequence seq(ctx());
    record_pool2d(ctx(), seq, tx, ty, c, n, h, w, s);
    seq.submit();
    std::vector<float> got = ty.download<float>();
    for (uint32_t ch = 0; ch < c * n; ++ch)
      for (uint32_t oy = 0; oy < ho; ++oy)
        for (uint32_t ox = 0; ox < wo; ++ox) {
          double acc = s.mode == PoolMode::max ? -1e30 : 0;
          int valid = 0;
          for (uint32_t ky = 0; ky < s.kh; ++ky)
            for (uint32_t kx = 0; kx < s.kw; ++kx) {
              int iy = int(oy * s.sh + ky) - int(s.ph), ix = int(ox * s.sw + kx) - int(s.pw);
              if (iy < 0 || ix < 0 || iy >= int(h) || ix >= int(w)) continue;
              float v = x[(std::size_t(ch) * h + iy) * w + ix];
              acc = s.mode == PoolMode::max ? std::max(acc, double(v)) : acc + v;
              ++valid;
            }
          if (s.mode == PoolMode::average) acc /= s.kh * s.kw;
          if (s.mode == PoolMode::average_valid) acc /= valid;
          ASSERT_NEAR(got[(std::size_t(ch) * ho + oy) * wo + ox], acc, 1e-5) << int(s.mode);
        }
  }
}

TEST_F(PoolTest, C4PoolingMatchesThePlainKernel) {
  if (!ctx().device().info().runs_shuffle_kernels()) GTEST_SKIP() << "no subgroup shuffles";
  const uint32_t c = 8, n = 2, h = 13, w = 10;
  std::vector<float> x = test::random_floats(std::size_t(c) * n * h * w, 22);
  Tensor tx = Tensor::from<float>(ctx(), x), x4 = Tensor::of<float>(ctx(), x.size());
  for (Pool2dShape s : {Pool2dShape{3, 3, 2, 2, 1, 1, PoolMode::max}, Pool2dShape{3, 3, 2, 2, 1, 1, PoolMode::average},
                        Pool2dShape{2, 3, 2, 1, 1, 0, PoolMode::average_valid},
                        Pool2dShape{h, w, 1, 1, 0, 0, PoolMode::average}}) {
    for (bool plain_output : {false, true}) {
      const std::size_t out = std::size_t(c) * n * s.out_h(h) * s.out_w(w);
      Tensor want = Tensor::of<float>(ctx(), out), y = Tensor::of<float>(ctx(), out), got = Tensor::of<float>(ctx(), out);
      Sequence seq(ctx());
      record_pool2d(ctx(), seq, tx, want, c, n, h, w, s);
      record_to_c4(ctx(), seq, tx, x4, c, n * h * w);
      record_pool2d_c4(ctx(), seq, x4, plain_output ? got : y, c, n, h, w, s, plain_output);
      if (!plain_output) record_from_c4(ctx(), seq, y, got, c, uint32_t(out / c));
      seq.submit();
      std::vector<float> a = want.download<float>(), b = got.download<float>();
      for (std::size_t i = 0; i < out; ++i) ASSERT_NEAR(a[i], b[i], 1e-6) << int(s.mode) << " plain " << plain_output;
    }
  }
}

TEST(FoldBatchNorm, EqualsConvolutionThenBatchNorm) {
  std::vector<float> w = {1, 2, 3, 4}, b = {0.5f, -1};  // 2 output channels of 2 weights
  std::vector<float> gamma = {2, 0.5f}, beta = {0.1f, 0.2f}, mean = {1, -2}, var = {4, 0.25f};
  fold_batch_norm(w, b, 2, gamma, beta, mean, var, 0);
  // Channel 0: scale 1 -> w (1, 2), b = 0.1 + (0.5 - 1) = -0.4; channel 1: scale 1 -> b = 0.2 + (-1 + 2).
  EXPECT_FLOAT_EQ(w[0], 1);
  EXPECT_FLOAT_EQ(b[0], -0.4f);
  EXPECT_FLOAT_EQ(w[3], 4);
  EXPECT_FLOAT_EQ(b[1], 1.2f);
}

}  // namespace
}  // namespace vkm
