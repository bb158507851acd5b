#pragma once
// Kernels that move values between layouts or sizes, for images laid out
// [C][N][H][W] (a batch of N, one image when N = 1): zero padding,
// depth-to-space, bilinear resize, conversion to and from row-major
// [N][H][W][C], concatenation along an axis, and PReLU.
#include <cstdint>

#include "compute/activation.hpp"

namespace vkm {

class Context;
class Sequence;
class Tensor;

// The shape of a batch of images: c channels, h x w pixels, n images, stored
// [c][n][h][w] (plain) or [ceil(c/4)][n][h][w][4] (channel quads): within a
// channel (quad) the n images follow each other, as ResNet-50's batches do.
struct Chw {
  uint32_t c = 1, h = 1, w = 1, n = 1;
  // The pixels of all images: the columns of a channel's plane.
  std::size_t pixels() const { return std::size_t(n) * h * w; }
  std::size_t size() const { return std::size_t(c) * pixels(); }
  // In channel quads (C4, compute/conv2d_c4.hpp): its quads, and the floats
  // of its C4 value (whole quads).
  uint32_t quads() const { return (c + 3) / 4; }
  std::size_t quad_floats() const { return std::size_t(quads()) * 4 * pixels(); }
};

// out (c,h,w) = in placed at (c0, y0, x0), zeros elsewhere.
void record_pad(Context& ctx, Sequence& seq, const Tensor& in, Chw in_shape, const Tensor& out, Chw out_shape,
                uint32_t c0, uint32_t y0, uint32_t x0);
void record_depth_to_space(Context& ctx, Sequence& seq, const Tensor& in, Chw in_shape, const Tensor& out,
                           uint32_t block);
// TFLite's RESIZE_BILINEAR (align_corners or half-pixel centres or neither),
// then optionally + residual (shaped as the output) and an activation (none,
// ReLU or ReLU6: the epilogue of a 1x1 convolution moved before the resize).
void record_resize_bilinear(Context& ctx, Sequence& seq, const Tensor& in, Chw in_shape, const Tensor& out,
                            uint32_t out_h, uint32_t out_w, bool align_corners, bool half_pixel_centers,
                            Activation activation = Activation::none, const Tensor* residual = nullptr);
void record_chw_to_hwc(Context& ctx, Sequence& seq, const Tensor& in, Chw shape, const Tensor& out);
void record_hwc_to_chw(Context& ctx, Sequence& seq, const Tensor& in, Chw shape, const Tensor& out);
// in viewed as [outer][axis_in][inner] -> out [outer][axis_out][inner] at axis_offset.
void record_copy_block(Context& ctx, Sequence& seq, const Tensor& in, const Tensor& out, uint32_t outer,
                       uint32_t axis_in, uint32_t axis_out, uint32_t axis_offset, uint32_t inner);
// out[i] = in[base + sum_a i_a * stride[a]], i decomposed over `size`
// (outermost first, unused axes of size 1): strided slices of any layout.
struct GatherShape {
  uint32_t size[4] = {1, 1, 1, 1};
  int32_t stride[4] = {0, 0, 0, 0};
  int32_t base = 0;
  std::size_t elements() const { return std::size_t(size[0]) * size[1] * size[2] * size[3]; }
};
void record_strided_gather(Context& ctx, Sequence& seq, const Tensor& in, const Tensor& out, const GatherShape& shape);
// alpha holds shape.c values (per_channel) or shape.size() values laid out like the input.
void record_prelu(Context& ctx, Sequence& seq, const Tensor& in, Chw shape, const Tensor& alpha, bool per_channel,
                  const Tensor& out);

// The same moves on channel quads C4 = [ceil(c/4)][n][h][w][4]
// (compute/conv2d_c4.hpp), a texel (four channels of a pixel) at a time;
// shapes count channels, and padding channels stay zero.
// Pad: the channel padding before (c0) a multiple of 4.
void record_pad_c4(Context& ctx, Sequence& seq, const Tensor& in, Chw in_shape, const Tensor& out, Chw out_shape,
                   uint32_t c0, uint32_t y0, uint32_t x0);
// Depth-to-space: output channels (in_shape.c / block^2) a multiple of 4.
void record_depth_to_space_c4(Context& ctx, Sequence& seq, const Tensor& in, Chw in_shape, const Tensor& out,
                              uint32_t block);
void record_resize_bilinear_c4(Context& ctx, Sequence& seq, const Tensor& in, Chw in_shape, const Tensor& out,
                               uint32_t out_h, uint32_t out_w, bool align_corners, bool half_pixel_centers,
                               Activation activation = Activation::none, const Tensor* residual = nullptr);
// C4 -> TFLite's row-major [n][h][w][c].
void record_c4_to_hwc(Context& ctx, Sequence& seq, const Tensor& in, Chw shape, const Tensor& out);

}  // namespace vkm
