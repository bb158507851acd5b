// The layout kernels (pad, depth-to-space, bilinear resize, CHW<->HWC,
// concatenation blocks, PReLU) and the sigmoid activation against CPU
// references on random inputs of awkward sizes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "compute/conv2d_c4.hpp"
#include "compute/elementwise.hpp"
#include "compute/error.hpp"
#include "compute/layout_ops.hpp"
#include "compute/sequence.hpp"
#include "compute/tensor.hpp"
#include "tests/vulkan_test.hpp"

namespace vkm {
namespace {

class LayoutOpsTest : public test::VulkanTest {
 protected:
  std::vector<float> run(const std::function<void(Sequence&, const Tensor&)>& record, std::size_t out_floats) {
    Tensor out = Tensor::of<float>(ctx(), out_floats);
    Sequence seq(ctx());
    seq.fill(out, 0x7fc00000u);  // NaN: every output value must be written
    record(seq, out);
    seq.submit();
    return out.download<float>();
  }
};

TEST_F(LayoutOpsTest, PadPlacesTheInputAndZeroesTheRest) {
  const Chw is{3, 5, 7}, os{6, 8, 9};
  std::vector<float> x = test::random_floats(is.size(), 1);
  Tensor tx = Tensor::from<float>(ctx(), x);
  auto y = run([&](Sequence& s, const Tensor& o) { record_pad(ctx(), s, tx, is, o, os, 2, 1, 2); }, os.size());
  for (uint32_t c = 0; c < os.c; ++c)
    for (uint32_t j = 0; j < os.h; ++j)
      for (uint32_t i = 0; i < os.w; ++i) {
        const int ci = int(c) - 2, ji = int(j) - 1, ii = int(i) - 2;
        const bool inside = ci >= 0 && ci < int(is.c) && ji >= 0 && ji < int(is.h) && ii >= 0 && ii < int(is.w);
        const float want = inside ? x[(std::size_t(ci) * is.h + ji) * is.w + ii] : 0.f;
        ASSERT_EQ(y[(std::size_t(c) * os.h + j) * os.w + i], want);
      }
}

TEST_F(LayoutOpsTest, DepthToSpaceFollowsTfliteNhwcOrder) {
  const uint32_t b = 2;
  const Chw is{12, 3, 5};
  std::vector<float> x = test::random_floats(is.size(), 2);
  Tensor tx = Tensor::from<float>(ctx(), x);
  const Chw os{is.c / 4, is.h * b, is.w * b};
  auto y = run([&](Sequence& s, const Tensor& o) { record_depth_to_space(ctx(), s, tx, is, o, b); }, os.size());
  // NHWC: out[y][x][c] = in[y/b][x/b][((y%b)*b + x%b)*Co + c].
  for (uint32_t c = 0; c < os.c; ++c)
    for (uint32_t j = 0; j < os.h; ++j)
      for (uint32_t i = 0; i < os.w; ++i) {
        const uint32_t cin = ((j % b) * b + i % b) * os.c + c;
        ASSERT_EQ(y[(std::size_t(c) * os.h + j) * os.w + i], x[(std::size_t(cin) * is.h + j / b) * is.w + i / b]);
      }
}

// TFLite's reference ResizeBilinear.
float resize_reference(const std::vector<float>& x, Chw is, uint32_t c, uint32_t j, uint32_t i, float sy, float sx,
                       bool half) {
  auto src = [&](uint32_t o, float scale, uint32_t size, int& lo, int& hi) {
    const float s = half ? (o + 0.5f) * scale - 0.5f : o * scale;
    lo = std::max(int(std::floor(s)), 0);
    hi = std::min(int(std::ceil(s)), int(size) - 1);
    return s - float(lo);
  };
  int y0, y1, x0, x1;
  const float ty = src(j, sy, is.h, y0, y1), tx = src(i, sx, is.w, x0, x1);
  auto at = [&](int yy, int xx) { return x[(std::size_t(c) * is.h + yy) * is.w + xx]; };
  return (at(y0, x0) * (1 - tx) + at(y0, x1) * tx) * (1 - ty) + (at(y1, x0) * (1 - tx) + at(y1, x1) * tx) * ty;
}

// Output sizes up and down, odd and even, and the three sampling rules.
struct ResizeCase {
  uint32_t oh, ow;
  bool align, half;
};
constexpr ResizeCase kResizeCases[] = {{14, 12, false, true}, {13, 17, false, true}, {14, 12, false, false},
                                       {11, 9, true, false},  {4, 3, false, true}};

// y ([C][oh][ow]) against the reference for input x of shape is.
void expect_resize(const std::vector<float>& y, const std::vector<float>& x, Chw is, const ResizeCase& k) {
  const float sy = k.align ? float(is.h - 1) / float(k.oh - 1) : float(is.h) / float(k.oh);
  const float sx = k.align ? float(is.w - 1) / float(k.ow - 1) : float(is.w) / float(k.ow);
  for (uint32_t c = 0; c < is.c; ++c)
    for (uint32_t j = 0; j < k.oh; ++j)
      for (uint32_t i = 0; i < k.ow; ++i)
        ASSERT_NEAR(y[(std::size_t(c) * k.oh + j) * k.ow + i], resize_reference(x, is, c, j, i, sy, sx, k.half), 1e-5f)
            << k.oh << "x" << k.ow;
}

TEST_F(LayoutOpsTest, ResizeBilinearMatchesTflite) {
  const Chw is{5, 7, 6};
  std::vector<float> x = test::random_floats(is.size(), 3);
  Tensor tx = Tensor::from<float>(ctx(), x);
  for (const ResizeCase& k : kResizeCases) {
    auto y = run([&](Sequence& s, const Tensor& o) {
      record_resize_bilinear(ctx(), s, tx, is, o, k.oh, k.ow, k.align, k.half);
    }, std::size_t(is.c) * k.oh * k.ow);
    expect_resize(y, x, is, k);
  }
}

TEST_F(LayoutOpsTest, ChwHwcRoundTrip) {
  const Chw s{7, 5, 3};
  std::vector<float> x = test::random_floats(s.size(), 4);
  Tensor tx = Tensor::from<float>(ctx(), x);
  auto hwc = run([&](Sequence& q, const Tensor& o) { record_chw_to_hwc(ctx(), q, tx, s, o); }, s.size());
  for (uint32_t c = 0; c < s.c; ++c)
    for (uint32_t p = 0; p < s.h * s.w; ++p) ASSERT_EQ(hwc[std::size_t(p) * s.c + c], x[std::size_t(c) * s.h * s.w + p]);
  Tensor th = Tensor::from<float>(ctx(), hwc);
  auto back = run([&](Sequence& q, const Tensor& o) { record_hwc_to_chw(ctx(), q, th, s, o); }, s.size());
  EXPECT_EQ(back, x);
}

TEST_F(LayoutOpsTest, CopyBlocksConcatenateAlongAnAxis) {
  const uint32_t outer = 3, inner = 5, a = 2, b = 4;
  std::vector<float> xa = test::random_floats(outer * a * inner, 5), xb = test::random_floats(outer * b * inner, 6);
  Tensor ta = Tensor::from<float>(ctx(), xa), tb = Tensor::from<float>(ctx(), xb);
  auto y = run([&](Sequence& s, const Tensor& o) {
    record_copy_block(ctx(), s, ta, o, outer, a, a + b, 0, inner);
    record_copy_block(ctx(), s, tb, o, outer, b, a + b, a, inner);
  }, outer * (a + b) * inner);
  for (uint32_t o = 0; o < outer; ++o)
    for (uint32_t k = 0; k < a + b; ++k)
      for (uint32_t i = 0; i < inner; ++i) {
        const float want = k < a ? xa[(o * a + k) * inner + i] : xb[(o * b + k - a) * inner + i];
        ASSERT_EQ(y[(o * (a + b) + k) * inner + i], want);
      }
}

TEST_F(LayoutOpsTest, PreluPerChannelAndPerElement) {
  const Chw s{6, 5, 3};
  std::vector<float> x = test::random_floats(s.size(), 7), alpha_c = test::random_floats(s.c, 8),
                     alpha_e = test::random_floats(s.size(), 9);
  Tensor tx = Tensor::from<float>(ctx(), x), tc = Tensor::from<float>(ctx(), alpha_c),
         te = Tensor::from<float>(ctx(), alpha_e);
  auto yc = run([&](Sequence& q, const Tensor& o) { record_prelu(ctx(), q, tx, s, tc, true, o); }, s.size());
  auto ye = run([&](Sequence& q, const Tensor& o) { record_prelu(ctx(), q, tx, s, te, false, o); }, s.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    ASSERT_EQ(yc[i], x[i] >= 0 ? x[i] : alpha_c[i / (s.h * s.w)] * x[i]);
    ASSERT_EQ(ye[i], x[i] >= 0 ? x[i] : alpha_e[i] * x[i]);
  }
}

TEST_F(LayoutOpsTest, SigmoidActivation) {
  std::vector<float> x = test::random_floats(1001, 10, -20.f, 20.f);
  Tensor tx = Tensor::from<float>(ctx(), x);
  auto y = run([&](Sequence& q, const Tensor& o) {
    record_activation(ctx(), q, tx, o, uint32_t(x.size()), Activation::sigmoid);
  }, x.size());
  for (std::size_t i = 0; i < x.size(); ++i) ASSERT_NEAR(y[i], 1.0 / (1.0 + std::exp(-double(x[i]))), 1e-6);
}

// --- The same moves on channel quads (C4) -------------------------------------------------------
// Each C4 kernel gets its input through to_c4 and gives its output back
// through from_c4, against the plain kernels' CPU references above, on
// channel counts with a partial quad; the output's padding channels must be
// zeros (the C4 operators rely on it).

class LayoutOpsC4Test : public LayoutOpsTest {
 protected:
  // record(seq, x4, y4) on x (plain, shape is) -> the output (plain, shape os).
  std::vector<float> via_c4(const std::vector<float>& x, Chw is, Chw os,
                            const std::function<void(Sequence&, const Tensor&, const Tensor&)>& record) {
    const std::size_t in_quads = (is.c + 3) / 4, out_quads = (os.c + 3) / 4;
    Tensor tx = Tensor::from<float>(ctx(), x);
    Tensor x4 = Tensor::of<float>(ctx(), in_quads * 4 * is.pixels()), y4 = Tensor::of<float>(ctx(), out_quads * 4 * os.pixels());
    Tensor y = Tensor::of<float>(ctx(), os.size());
    Sequence seq(ctx());
    seq.fill(y4, 0x7fc00000u);  // NaN: every output texel must be written
    record_to_c4(ctx(), seq, tx, x4, is.c, uint32_t(is.pixels()));
    record(seq, x4, y4);
    record_from_c4(ctx(), seq, y4, y, os.c, uint32_t(os.pixels()));
    seq.submit();
    const std::vector<float> quads = y4.download<float>();
    for (std::size_t q = 0; q < out_quads; ++q)
      for (std::size_t pixel = 0; pixel < os.pixels(); ++pixel)
        for (std::size_t k = 0; k < 4; ++k)
          if (4 * q + k >= os.c) {
            EXPECT_EQ(quads[(q * os.pixels() + pixel) * 4 + k], 0.f) << "padding channel " << 4 * q + k;
          }
    return y.download<float>();
  }
};

TEST_F(LayoutOpsC4Test, PadPlacesTheInputAndZeroesTheRest) {
  const Chw is{6, 5, 7}, os{13, 8, 9};
  std::vector<float> x = test::random_floats(is.size(), 21);
  auto y = via_c4(x, is, os, [&](Sequence& s, const Tensor& x4, const Tensor& y4) { record_pad_c4(ctx(), s, x4, is, y4, os, 4, 1, 2); });
  for (uint32_t c = 0; c < os.c; ++c)
    for (uint32_t j = 0; j < os.h; ++j)
      for (uint32_t i = 0; i < os.w; ++i) {
        const int ci = int(c) - 4, ji = int(j) - 1, ii = int(i) - 2;
        const bool inside = ci >= 0 && ci < int(is.c) && ji >= 0 && ji < int(is.h) && ii >= 0 && ii < int(is.w);
        ASSERT_EQ(y[(std::size_t(c) * os.h + j) * os.w + i], inside ? x[(std::size_t(ci) * is.h + ji) * is.w + ii] : 0.f);
      }
  Tensor t = Tensor::of<float>(ctx(), 4096);
  Sequence seq(ctx());
  EXPECT_THROW(record_pad_c4(ctx(), seq, t, is, t, os, 2, 1, 2), Error) << "channel padding before of 2";
  EXPECT_THROW(record_pad_c4(ctx(), seq, t, is, t, {13, 5, 9}, 4, 1, 2), Error) << "does not fit";
}

TEST_F(LayoutOpsC4Test, DepthToSpaceFollowsTfliteNhwcOrder) {
  const uint32_t b = 2;
  const Chw is{32, 3, 5}, os{8, 6, 10};
  std::vector<float> x = test::random_floats(is.size(), 22);
  auto y = via_c4(x, is, os, [&](Sequence& s, const Tensor& x4, const Tensor& y4) { record_depth_to_space_c4(ctx(), s, x4, is, y4, b); });
  for (uint32_t c = 0; c < os.c; ++c)
    for (uint32_t j = 0; j < os.h; ++j)
      for (uint32_t i = 0; i < os.w; ++i) {
        const uint32_t cin = ((j % b) * b + i % b) * os.c + c;
        ASSERT_EQ(y[(std::size_t(c) * os.h + j) * os.w + i], x[(std::size_t(cin) * is.h + j / b) * is.w + i / b]);
      }
  Tensor t = Tensor::of<float>(ctx(), 4096);
  Sequence seq(ctx());
  EXPECT_THROW(record_depth_to_space_c4(ctx(), seq, t, {12, 3, 5}, t, 2), Error) << "3 output channels";
}

TEST_F(LayoutOpsC4Test, ResizeBilinearMatchesTflite) {
  const Chw is{6, 7, 6};
  std::vector<float> x = test::random_floats(is.size(), 23);
  for (const ResizeCase& k : kResizeCases) {
    const Chw os{is.c, k.oh, k.ow};
    auto y = via_c4(x, is, os, [&](Sequence& s, const Tensor& x4, const Tensor& y4) {
      record_resize_bilinear_c4(ctx(), s, x4, is, y4, k.oh, k.ow, k.align, k.half);
    });
    expect_resize(y, x, is, k);
  }
}

TEST_F(LayoutOpsC4Test, QuadsGoStraightToTfliteOrder) {
  for (const Chw s : {Chw{7, 5, 3}, Chw{8, 2, 9}, Chw{1, 4, 4}}) {
    std::vector<float> x = test::random_floats(s.size(), 24);
    Tensor tx = Tensor::from<float>(ctx(), x), x4 = Tensor::of<float>(ctx(), std::size_t((s.c + 3) / 4) * 4 * s.h * s.w);
    auto hwc = run([&](Sequence& q, const Tensor& o) {
      record_to_c4(ctx(), q, tx, x4, s.c, s.h * s.w);
      record_c4_to_hwc(ctx(), q, x4, s, o);
    }, s.size());
    for (uint32_t c = 0; c < s.c; ++c)
      for (uint32_t p = 0; p < s.h * s.w; ++p) ASSERT_EQ(hwc[std::size_t(p) * s.c + c], x[std::size_t(c) * s.h * s.w + p]);
  }
}

// A batch [C][N][H][W] (plain) or [C/4][N][H][W][4] (C4): every kernel gives
// each image what a call on that image alone gives, in both layouts.
TEST_F(LayoutOpsC4Test, BatchesAreImagesOneAfterAnother) {
  const uint32_t n = 3;
  // Image k of a batch [c][n][h][w], and a batch from images.
  auto image = [](const std::vector<float>& v, Chw s, uint32_t k) {
    std::vector<float> out;
    for (uint32_t c = 0; c < s.c; ++c) {
      const auto at = v.begin() + std::ptrdiff_t((std::size_t(c) * s.n + k) * s.h * s.w);
      out.insert(out.end(), at, at + std::ptrdiff_t(s.h * s.w));
    }
    return out;
  };
  // The batched result of record on the batch against record on each image.
  struct Op {
    const char* name;
    Chw is, os;  // of one image
    std::function<void(Sequence&, const Tensor&, Chw, const Tensor&, Chw)> plain, quads;
  };
  const std::vector<Op> ops = {
      {"pad", {6, 5, 7}, {13, 8, 9},
       [&](Sequence& s, const Tensor& x, Chw is, const Tensor& y, Chw os) { record_pad(ctx(), s, x, is, y, os, 4, 1, 2); },
       [&](Sequence& s, const Tensor& x, Chw is, const Tensor& y, Chw os) { record_pad_c4(ctx(), s, x, is, y, os, 4, 1, 2); }},
      {"depth_to_space", {32, 3, 5}, {8, 6, 10},
       [&](Sequence& s, const Tensor& x, Chw is, const Tensor& y, Chw) { record_depth_to_space(ctx(), s, x, is, y, 2); },
       [&](Sequence& s, const Tensor& x, Chw is, const Tensor& y, Chw) { record_depth_to_space_c4(ctx(), s, x, is, y, 2); }},
      {"resize_bilinear", {6, 7, 6}, {6, 11, 4},
       [&](Sequence& s, const Tensor& x, Chw is, const Tensor& y, Chw os) {
         record_resize_bilinear(ctx(), s, x, is, y, os.h, os.w, false, true);
       },
       [&](Sequence& s, const Tensor& x, Chw is, const Tensor& y, Chw os) {
         record_resize_bilinear_c4(ctx(), s, x, is, y, os.h, os.w, false, true);
       }},
  };
  for (const Op& op : ops) {
    SCOPED_TRACE(op.name);
    const Chw bis{op.is.c, op.is.h, op.is.w, n}, bos{op.os.c, op.os.h, op.os.w, n};
    const std::vector<float> x = test::random_floats(bis.size(), 28);
    Tensor tx = Tensor::from<float>(ctx(), x);
    const std::vector<float> plain = run([&](Sequence& s, const Tensor& y) { op.plain(s, tx, bis, y, bos); }, bos.size());
    const std::vector<float> quads = via_c4(x, bis, bos, [&](Sequence& s, const Tensor& x4, const Tensor& y4) { op.quads(s, x4, bis, y4, bos); });
    for (uint32_t k = 0; k < n; ++k) {
      Tensor one = Tensor::from<float>(ctx(), image(x, bis, k));
      const std::vector<float> want = run([&](Sequence& s, const Tensor& y) { op.plain(s, one, op.is, y, op.os); }, op.os.size());
      EXPECT_EQ(image(plain, bos, k), want) << "image " << k << ", plain";
      EXPECT_EQ(image(quads, bos, k), want) << "image " << k << ", C4";
    }
  }
  // To TFLite's NHWC: the images one after another, each [h][w][c].
  const Chw s{7, 5, 3, n};
  const std::vector<float> x = test::random_floats(s.size(), 29);
  Tensor tx = Tensor::from<float>(ctx(), x), x4 = Tensor::of<float>(ctx(), s.quad_floats());
  const std::vector<float> from_plain = run([&](Sequence& q, const Tensor& o) { record_chw_to_hwc(ctx(), q, tx, s, o); }, s.size());
  const std::vector<float> from_quads = run([&](Sequence& q, const Tensor& o) {
    record_to_c4(ctx(), q, tx, x4, s.c, uint32_t(s.pixels()));
    record_c4_to_hwc(ctx(), q, x4, s, o);
  }, s.size());
  for (uint32_t k = 0; k < n; ++k)
    for (uint32_t p = 0; p < s.h * s.w; ++p)
      for (uint32_t c = 0; c < s.c; ++c) {
        const float want = x[(std::size_t(c) * n + k) * s.h * s.w + p];
        ASSERT_EQ(from_plain[(std::size_t(k) * s.h * s.w + p) * s.c + c], want);
        ASSERT_EQ(from_quads[(std::size_t(k) * s.h * s.w + p) * s.c + c], want);
      }
  Tensor back = Tensor::from<float>(ctx(), from_plain);
  EXPECT_EQ(run([&](Sequence& q, const Tensor& o) { record_hwc_to_chw(ctx(), q, back, s, o); }, s.size()), x);
}

TEST_F(LayoutOpsC4Test, ElementwiseOnQuadsKeepsThePaddingZero) {
  const Chw s{6, 5, 3};
  std::vector<float> a = test::random_floats(s.size(), 25), b = test::random_floats(s.size(), 26);
  std::vector<float> slopes = test::random_floats(8, 27);
  slopes[6] = slopes[7] = 0.f;
  Tensor tb = Tensor::from<float>(ctx(), b), b4 = Tensor::of<float>(ctx(), 8 * s.h * s.w);
  Tensor tslopes = Tensor::from<float>(ctx(), slopes);
  struct Case { EltwiseOp op; Activation act; };
  for (Case k : {Case{EltwiseOp::add, Activation::none}, Case{EltwiseOp::add, Activation::relu6}, Case{EltwiseOp::mul, Activation::relu},
                 Case{EltwiseOp::copy, Activation::prelu}, Case{EltwiseOp::copy, Activation::relu}}) {
    auto y = via_c4(a, s, s, [&](Sequence& q, const Tensor& a4, const Tensor& y4) {
      record_to_c4(ctx(), q, tb, b4, s.c, s.h * s.w);
      record_eltwise_c4(ctx(), q, k.op, a4, b4, y4, s, k.act, k.act == Activation::prelu ? &tslopes : nullptr);
    });
    for (std::size_t i = 0; i < a.size(); ++i) {
      float v = k.op == EltwiseOp::add ? a[i] + b[i] : k.op == EltwiseOp::mul ? a[i] * b[i] : a[i];
      if (k.act == Activation::relu) v = std::max(v, 0.f);
      if (k.act == Activation::relu6) v = std::clamp(v, 0.f, 6.f);
      if (k.act == Activation::prelu && v < 0) v *= slopes[i / (s.h * s.w)];
      ASSERT_EQ(y[i], v) << i << " op " << int(k.op) << " activation " << int(k.act);
    }
  }
  Tensor t = Tensor::of<float>(ctx(), 4096);
  Sequence seq(ctx());
  EXPECT_THROW(record_eltwise_c4(ctx(), seq, EltwiseOp::copy, t, t, tb, s, Activation::sigmoid), Error) << "sigmoid";
  EXPECT_THROW(record_eltwise_c4(ctx(), seq, EltwiseOp::copy, t, t, tb, s, Activation::prelu), Error) << "no slopes";
  EXPECT_THROW(record_eltwise_c4(ctx(), seq, EltwiseOp::add, t, t, t, s, Activation::none), Error) << "aliased output";
}

}  // namespace
}  // namespace vkm
