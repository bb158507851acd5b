#pragma once
// ResNet-50 exactly as torchvision defines it (7x7/2 stem, 3x3/2 max-pool,
// Bottleneck blocks [3, 4, 6, 3] with the stride on the 3x3 convolution and
// a strided 1x1 projection in the first block of each stage, global average
// pool), on the Vulkan operators, batch-norm folded at load. Weights are bound
// by their PyTorch names under a prefix ("" for the body module,
// "main_encoder." for the hand module).
//
// Two layouts of the activations: plain [C][N][H][W] with im2col + GEMM
// (GPUs), and channel quads C4 with the implicit-GEMM convolution
// (compute/conv2d_c4.hpp; lavapipe, about 3x faster there). The device picks;
// VKMOCAP_RESNET_LAYOUT=plain|c4 overrides. Input and features are plain in both.
#include <memory>
#include <string>
#include <vector>

#include "compute/conv2d.hpp"
#include "compute/conv2d_c4.hpp"
#include "compute/tensor_pool.hpp"
#include "models/formats/checkpoint.hpp"

namespace vkm::models {

class ResNet50 {
 public:
  enum class Layout { plain, c4 };
  // The layout for this device: c4 on CPU devices with subgroup shuffles.
  static Layout layout_for(const DeviceInfo& device);

  ResNet50(Context& context, const Gemm& gemm, const formats::StateDict& weights, const std::string& prefix = "");

  // input [3][N][H][W] -> features [2048][N]; intermediates come from `pool`.
  void record(Sequence& seq, const Tensor& input, const Tensor& features, uint32_t n, uint32_t h, uint32_t w,
              TensorPool& pool) const;

  static constexpr uint32_t kFeatures = 2048;
  // Multiply-accumulates of one forward at h x w.
  double macs(uint32_t h, uint32_t w) const;

 private:
  // A convolution with its batch-norm folded, in the network's layout.
  struct Conv {
    std::unique_ptr<Conv2d> plain;
    std::unique_ptr<Conv2dC4> c4;
    const Conv2dShape& shape() const { return plain ? plain->shape() : c4->shape(); }
    explicit operator bool() const { return plain || c4; }
  };
  struct Block {
    Conv conv1, conv2, conv3, downsample;
  };
  Conv conv_bn(const formats::StateDict& sd, const std::string& conv, const std::string& bn, Conv2dShape shape,
               Activation act);
  // Records conv (with its im2col scratch from the pool in the plain layout); returns the output tensor.
  const Tensor& run(Sequence& seq, const Conv& conv, const Tensor& x, uint32_t n, uint32_t& h, uint32_t& w,
                    TensorPool& pool, const Tensor* residual = nullptr) const;

  Context& ctx_;
  const Gemm& gemm_;
  std::string prefix_;
  Layout layout_;
  Conv stem_;
  std::vector<Block> blocks_;
  std::vector<std::string> block_names_;  // "layer1.0", ... (labels of the timings)
};

}  // namespace vkm::models
