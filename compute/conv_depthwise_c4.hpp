#pragma once
// Depthwise convolution on channel quads C4 = [C/4][N][H][W][4] (N images):
// every channel convolved with its own kh x kw filter, with bias and an
// activation (ReLU, ReLU6, sigmoid or PReLU with a slope per channel) in the
// epilogue (shaders/conv_depthwise_c4.comp). Beside Conv2dC4 it puts the
// depthwise-separable networks (MediaPipe's) on the C4 path: a texel is one
// pixel's four channels, so any width and any padding (TFLite's SAME puts
// the odd pixel after) work alike.
#include <cstdint>
#include <span>
#include <vector>

#include "compute/activation.hpp"
#include "compute/conv2d.hpp"
#include "compute/tensor.hpp"

namespace vkm {

class Context;
class Sequence;

// Weights [c][kh][kw] -> texel (c/4)*kh*kw + tap, component c%4; zero past c
// up to a multiple of 4.
std::vector<float> pack_depthwise_c4_weights(std::span<const float> weights, uint32_t channels, uint32_t taps);

class DepthwiseConvC4 {
 public:
  // shape.groups == shape.cin == shape.cout (depth multiplier 1); any channel
  // count (the quads past it compute zeros when its input's padding channels
  // are zero and the activation keeps 0 at 0: no sigmoid then). weights [c][1][kh][kw]; bias
  // [c] or empty; prelu_slopes [c] with Activation::prelu.
  DepthwiseConvC4(Context& context, Conv2dShape shape, std::span<const float> weights, std::span<const float> bias,
                  Activation activation, std::span<const float> prelu_slopes = {}, uint32_t run = 4);

  const Conv2dShape& shape() const { return shape_; }
  uint32_t quads() const { return (shape_.cin + 3) / 4; }
  // input C4 [quads][n][h][w] -> output C4 [quads][n][ho][wo].
  void record(Sequence& seq, const Tensor& input, const Tensor& output, uint32_t n, uint32_t h, uint32_t w) const;

 private:
  Context& ctx_;
  Conv2dShape shape_;
  Activation activation_;
  uint32_t run_;
  Tensor weights_, bias_, slopes_;
};

}  // namespace vkm
