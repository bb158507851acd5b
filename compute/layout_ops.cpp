#include "compute/layout_ops.hpp"

#include <algorithm>

#include "compute/context.hpp"
#include "compute/error.hpp"
#include "compute/quotient.hpp"
#include "compute/sequence.hpp"
#include "compute/tensor.hpp"
#include "shaders/shader_ids.hpp"

namespace vkm {
namespace {

// Matches shaders/layout_params.glsl.
struct LayoutPush {
  uint32_t C, H, W, Co, Ho, Wo;
  int32_t c0, y0, x0;
  uint32_t block;
  float scale_y, scale_x;
  uint32_t half_pixel;
  uint32_t outer, axis_in, axis_out, axis_offset, inner;
  uint32_t to_hwc;
  uint32_t images;
};

Groups grid(Context& ctx, std::size_t invocations) { return spread_groups(ctx.device().info(), invocations); }

void need(const Tensor& t, std::size_t floats, const char* what) {
  if (t.bytes() < floats * 4) throw Error(std::string(what) + ": tensor smaller than the activation");
}

LayoutPush push_for(Chw in, Chw out) {
  LayoutPush p{};
  p.C = in.c, p.H = in.h, p.W = in.w, p.Co = out.c, p.Ho = out.h, p.Wo = out.w;
  p.images = in.n;
  return p;
}

// For kernels that treat every (channel, image) plane alike (padding,
// resizing): a batch of n images of c channels is c*n planes of one image,
// plane c*n + image in [C][N][H][W].
Chw as_planes(Chw s) { return {s.c * s.n, s.h, s.w, 1}; }

// TFLite's input pixels per output pixel.
float resize_scale(uint32_t in_size, uint32_t out_size, bool align_corners) {
  if (align_corners && out_size > 1) return float(in_size - 1) / float(out_size - 1);
  return float(in_size) / float(out_size);
}

}  // namespace

void record_pad(Context& ctx, Sequence& seq, const Tensor& in, Chw is, const Tensor& out, Chw os, uint32_t c0,
                uint32_t y0, uint32_t x0) {
  if (c0 + is.c > os.c || y0 + is.h > os.h || x0 + is.w > os.w) throw Error("pad: input does not fit the output");
  if (is.n != os.n) throw Error("pad: input and output batches differ");
  need(in, is.size(), "pad"), need(out, os.size(), "pad");
  LayoutPush p = push_for(as_planes(is), as_planes(os));
  p.c0 = int32_t(c0 * is.n), p.y0 = int32_t(y0), p.x0 = int32_t(x0);
  seq.dispatch(ctx.kernel(shaders::id::pad), {vkm::in(in), vkm::out(out)}, p, grid(ctx, os.size()));
}

void record_depth_to_space(Context& ctx, Sequence& seq, const Tensor& in, Chw is, const Tensor& out, uint32_t b) {
  if (b == 0 || is.c % (b * b)) throw Error("depth_to_space: channels not divisible by block^2");
  const Chw os{is.c / (b * b), is.h * b, is.w * b, is.n};
  need(in, is.size(), "depth_to_space"), need(out, os.size(), "depth_to_space");
  LayoutPush p = push_for(is, os);
  p.block = b;
  seq.dispatch(ctx.kernel(shaders::id::depth_to_space), {vkm::in(in), vkm::out(out)}, p, grid(ctx, os.size()));
}

void record_resize_bilinear(Context& ctx, Sequence& seq, const Tensor& in, Chw is, const Tensor& out, uint32_t oh,
                            uint32_t ow, bool align_corners, bool half_pixel, Activation activation,
                            const Tensor* residual) {
  if (oh == 0 || ow == 0) throw Error("resize_bilinear: empty output");
  if (activation != Activation::none && activation != Activation::relu && activation != Activation::relu6)
    throw Error("resize_bilinear: the epilogue takes no activation but ReLU and ReLU6");
  const Chw os{is.c, oh, ow, is.n};
  need(in, is.size(), "resize_bilinear"), need(out, os.size(), "resize_bilinear");
  if (residual) need(*residual, os.size(), "resize_bilinear: residual");
  LayoutPush p = push_for(as_planes(is), as_planes(os));
  p.scale_y = resize_scale(is.h, oh, align_corners), p.scale_x = resize_scale(is.w, ow, align_corners);
  p.half_pixel = half_pixel ? 1 : 0;
  // (without a residual the input stands in for its binding, never read)
  seq.dispatch(ctx.kernel(shaders::id::resize_bilinear), {vkm::in(in), vkm::out(out), vkm::in(residual ? *residual : in)},
               p, grid(ctx, os.size()), {uint32_t(activation), residual ? 1u : 0u});
}

void record_chw_to_hwc(Context& ctx, Sequence& seq, const Tensor& in, Chw s, const Tensor& out) {
  need(in, s.size(), "chw_to_hwc"), need(out, s.size(), "chw_to_hwc");
  // (a transpose of [C][pixels]: the images of a batch are more rows)
  const Chw rows{s.c, s.n * s.h, s.w};
  LayoutPush p = push_for(rows, rows);
  p.to_hwc = 1;
  seq.dispatch(ctx.kernel(shaders::id::chw_hwc), {vkm::in(in), vkm::out(out)}, p, grid(ctx, s.size()));
}

void record_hwc_to_chw(Context& ctx, Sequence& seq, const Tensor& in, Chw s, const Tensor& out) {
  need(in, s.size(), "hwc_to_chw"), need(out, s.size(), "hwc_to_chw");
  const Chw rows{s.c, s.n * s.h, s.w};
  LayoutPush p = push_for(rows, rows);
  p.to_hwc = 0;
  seq.dispatch(ctx.kernel(shaders::id::chw_hwc), {vkm::in(in), vkm::out(out)}, p, grid(ctx, s.size()));
}

void record_copy_block(Context& ctx, Sequence& seq, const Tensor& in, const Tensor& out, uint32_t outer,
                       uint32_t axis_in, uint32_t axis_out, uint32_t axis_offset, uint32_t inner) {
  if (axis_offset + axis_in > axis_out) throw Error("copy_block: block does not fit the output axis");
  const std::size_t n = std::size_t(outer) * axis_in * inner;
  need(in, n, "copy_block"), need(out, std::size_t(outer) * axis_out * inner, "copy_block");
  LayoutPush p{};
  p.outer = outer, p.axis_in = axis_in, p.axis_out = axis_out, p.axis_offset = axis_offset, p.inner = inner;
  // The output is written in parts by several dispatches: read-write keeps them ordered.
  seq.dispatch(ctx.kernel(shaders::id::copy_block), {vkm::in(in), vkm::inout(out)}, p, grid(ctx, n));
}

void record_strided_gather(Context& ctx, Sequence& seq, const Tensor& in, const Tensor& out, const GatherShape& g) {
  const std::size_t n = g.elements();
  need(out, n, "strided_gather");
  // The extreme input offsets must lie inside the input.
  int64_t lo = g.base, hi = g.base;
  for (int a = 0; a < 4; ++a) {
    const int64_t reach = int64_t(g.size[a] - 1) * g.stride[a];
    (reach < 0 ? lo : hi) += reach;
  }
  if (lo < 0 || uint64_t(hi) >= in.bytes() / 4) throw Error("strided_gather: slice outside the input");
  struct {
    uint32_t size[4];
    int32_t stride[4];
    int32_t base;
    uint32_t total;
  } p{};
  for (int a = 0; a < 4; ++a) p.size[a] = g.size[a], p.stride[a] = g.stride[a];
  p.base = g.base, p.total = uint32_t(n);
  seq.dispatch(ctx.kernel(shaders::id::strided_gather), {vkm::in(in), vkm::out(out)}, p, grid(ctx, n));
}

void record_prelu(Context& ctx, Sequence& seq, const Tensor& in, Chw s, const Tensor& alpha, bool per_channel,
                  const Tensor& out) {
  need(in, s.size(), "prelu"), need(out, s.size(), "prelu");
  need(alpha, per_channel ? s.c : s.size(), "prelu alpha");
  struct {
    uint32_t n, plane;
  } p{uint32_t(s.size()), uint32_t(s.pixels())};
  seq.dispatch(ctx.kernel(shaders::id::prelu), {vkm::in(in), vkm::in(alpha), vkm::out(out)}, p, grid(ctx, s.size()),
               {per_channel ? 1u : 0u});
}

// --- Channel quads ---------------------------------------------------------------------------

namespace {

// The C4 kernels split a texel index with float divisions (compute/quotient.hpp).
void fits_quotient(std::size_t texels, const char* what) {
  if (texels >= kFloatQuotientLimit) throw Error(std::string(what) + ": more than 2^22 texels");
}

}  // namespace

void record_pad_c4(Context& ctx, Sequence& seq, const Tensor& in, Chw is, const Tensor& out, Chw os, uint32_t c0,
                   uint32_t y0, uint32_t x0) {
  if (c0 + is.c > os.c || y0 + is.h > os.h || x0 + is.w > os.w) throw Error("pad (C4): input does not fit the output");
  if (c0 % 4) throw Error("pad (C4): the channel padding before must be whole quads");
  if (is.n != os.n) throw Error("pad (C4): input and output batches differ");
  need(in, is.quad_floats(), "pad (C4)"), need(out, os.quad_floats(), "pad (C4)");
  fits_quotient(os.quad_floats() / 4, "pad (C4)");
  LayoutPush p = push_for(as_planes({is.quads(), is.h, is.w, is.n}), as_planes({os.quads(), os.h, os.w, os.n}));
  p.c0 = int32_t(c0 / 4 * is.n), p.y0 = int32_t(y0), p.x0 = int32_t(x0);
  seq.dispatch(ctx.kernel(shaders::id::pad_c4), {texels(in, 4), vkm::out(out)}, p, grid(ctx, os.quad_floats() / 4));
}

void record_depth_to_space_c4(Context& ctx, Sequence& seq, const Tensor& in, Chw is, const Tensor& out, uint32_t b) {
  if (b == 0 || is.c % (b * b)) throw Error("depth_to_space (C4): channels not divisible by block^2");
  const Chw os{is.c / (b * b), is.h * b, is.w * b, is.n};
  if (os.c % 4) throw Error("depth_to_space (C4): output channels must be whole quads");
  need(in, is.quad_floats(), "depth_to_space (C4)"), need(out, os.quad_floats(), "depth_to_space (C4)");
  fits_quotient(os.quad_floats() / 4, "depth_to_space (C4)");
  LayoutPush p = push_for({is.quads(), is.h, is.w, is.n}, {os.quads(), os.h, os.w, os.n});
  p.block = b;
  seq.dispatch(ctx.kernel(shaders::id::depth_to_space_c4), {texels(in, 4), vkm::out(out)}, p,
               grid(ctx, os.quad_floats() / 4));
}

void record_resize_bilinear_c4(Context& ctx, Sequence& seq, const Tensor& in, Chw is, const Tensor& out, uint32_t oh,
                               uint32_t ow, bool align_corners, bool half_pixel, Activation activation,
                               const Tensor* residual) {
  if (oh == 0 || ow == 0) throw Error("resize_bilinear (C4): empty output");
  // (ReLU and ReLU6 keep padding channels zero; sigmoid would not)
  if (activation != Activation::none && activation != Activation::relu && activation != Activation::relu6)
    throw Error("resize_bilinear (C4): the epilogue takes no activation but ReLU and ReLU6");
  const Chw os{is.c, oh, ow, is.n};
  need(in, is.quad_floats(), "resize_bilinear (C4)"), need(out, os.quad_floats(), "resize_bilinear (C4)");
  if (residual) need(*residual, os.quad_floats(), "resize_bilinear (C4): residual");
  fits_quotient(os.quad_floats() / 4, "resize_bilinear (C4)");
  LayoutPush p = push_for(as_planes({is.quads(), is.h, is.w, is.n}), as_planes({os.quads(), os.h, os.w, os.n}));
  p.scale_y = resize_scale(is.h, oh, align_corners), p.scale_x = resize_scale(is.w, ow, align_corners);
  p.half_pixel = half_pixel ? 1 : 0;
  seq.dispatch(ctx.kernel(shaders::id::resize_bilinear_c4),
               {texels(in, 4), vkm::out(out), texels(residual ? *residual : in, 4)}, p, grid(ctx, os.quad_floats() / 4),
               {uint32_t(activation), residual ? 1u : 0u});
}

void record_c4_to_hwc(Context& ctx, Sequence& seq, const Tensor& in, Chw s, const Tensor& out) {
  need(in, s.quad_floats(), "c4_to_hwc"), need(out, s.size(), "c4_to_hwc");
  fits_quotient(s.quad_floats() / 4, "c4_to_hwc");
  struct {
    uint32_t c, columns;
  } p{s.c, uint32_t(s.pixels())};
  seq.dispatch(ctx.kernel(shaders::id::c4_to_hwc), {texels(in, 4), vkm::out(out)}, p, grid(ctx, s.quad_floats() / 4));
}

}  // namespace vkm
