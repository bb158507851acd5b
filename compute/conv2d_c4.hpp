#pragma once
// Convolution, pooling and layout conversion on activations in channel quads,
// C4 = [C/4][N][H][W][4]: texel (c4, pixel) holds channels 4c4 .. 4c4+3 of a
// pixel. This is the layout lavapipe wants (compute/README.md): kernels fetch
// four channels as one RGBA32F texel — eight 16-byte loads and a transpose per
// 8 lanes, the cost of one 8-float gather for four times the data, where a
// storage-buffer load is a loop over the lanes. The convolution is an implicit
// GEMM (shaders/conv_c4.comp): no im2col buffer, bias, residual and
// activation in its epilogue. Channel counts of C4 tensors are multiples of 4;
// to_c4 pads others (an RGB image) with zero channels.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "compute/activation.hpp"
#include "compute/conv2d.hpp"
#include "compute/tensor.hpp"

namespace vkm {

class Context;
class Sequence;
struct DeviceInfo;

// The register tiles of the two C4 convolution kernels; a workgroup is one
// subgroup of s lanes.
// - conv_c4, lanes over pixels: s*r output channels by s*tn pixels.
// - conv_c4_channel_lanes, lanes over output channel quads: 4*s channels by p
//   pixels, p free. It takes the pixel counts conv_c4's tiles fit badly (at
//   batch 1 ResNet's 784, 196 and 49 pixels against tiles of 32).
struct ConvC4Tile {
  static constexpr uint32_t kAutoPixels = ~0u;
  uint32_t s = 8, r = 1, tn = 2;
  // Pixels of a conv_c4_channel_lanes tile: kAutoPixels picks per call
  // (channel_lane_pixels), 0 always runs conv_c4.
  uint32_t p = kAutoPixels;
  // The device's subgroup size, tn = 2, r = 16 / s (bench/README.md);
  // VKMOCAP_CONV_C4=S:R:TN and VKMOCAP_CONV_C4_PIXELS=P override.
  static ConvC4Tile for_device(const DeviceInfo& device);
  static ConvC4Tile parse(const std::string& text);
  std::string describe() const;
  // conv_c4_channel_lanes' pixels per tile for `columns` output pixels and
  // `cout` channels, or 0 where conv_c4 computes no more padding.
  uint32_t channel_lane_pixels(uint64_t columns, uint32_t cout) const;
  // Output channels a conv_c4_channel_lanes tile covers.
  uint32_t channel_lane_channels() const { return 4 * s; }
};

// Whether a network on this device keeps its activations in channel quads:
// on CPU devices with subgroup shuffles (the C4 convolutions need them). The
// environment variable `override_variable` (plain or c4) overrides; c4 on a
// device without shuffles stays plain, any other value is an error.
bool runs_channel_quads(const DeviceInfo& device, const char* override_variable);

// Weights [cout][cin][kh][kw] -> texels (m/s)*(taps*cin4*s) + q*s + m%s with
// q = (ky*kw + kx)*cin4 + c/4, component c%4; zero past cin, and past cout up
// to a multiple of tile_channels (a multiple of s) so whole tiles can be read.
std::vector<float> pack_conv_c4_weights(std::span<const float> weights, const Conv2dShape& shape, uint32_t s,
                                        uint32_t tile_channels);

class Conv2dC4 {
 public:
  // shape.groups must be 1 and shape.cout a multiple of 4; any cin (padded to
  // quads) and any padding (reads outside the input are zeros).
  // Activation::prelu takes prelu_slopes [cout].
  Conv2dC4(Context& context, Conv2dShape shape, std::span<const float> weights, std::span<const float> bias,
           Activation activation, ConvC4Tile tile, std::span<const float> prelu_slopes = {});

  const Conv2dShape& shape() const { return shape_; }
  uint32_t input_quads() const { return (shape_.cin + 3) / 4; }
  // input C4 [cin4][n][h][w] -> output C4 [cout/4][n][ho][wo]; residual like the output.
  void record(Sequence& seq, const Tensor& input, const Tensor& output, uint32_t n, uint32_t h, uint32_t w,
              const Tensor* residual = nullptr) const;

 private:
  Context& ctx_;
  Conv2dShape shape_;
  Activation activation_;
  ConvC4Tile tile_;
  Tensor weights_, bias_, slopes_, no_residual_;
};

// Plain [c][columns] -> C4 [ceil(c/4)][columns] (zero channels past c), and back (dropping them).
void record_to_c4(Context& ctx, Sequence& seq, const Tensor& in, const Tensor& out, uint32_t c, uint32_t columns);
void record_from_c4(Context& ctx, Sequence& seq, const Tensor& in, const Tensor& out, uint32_t c, uint32_t columns);

// Pooling C4 -> C4, or -> plain [c][n*ho*wo] when plain_output (pooled features).
void record_pool2d_c4(Context& ctx, Sequence& seq, const Tensor& input, const Tensor& output, uint32_t c, uint32_t n,
                      uint32_t h, uint32_t w, const Pool2dShape& shape, bool plain_output = false);

}  // namespace vkm
