#pragma once
// 2-D convolution and pooling on activations laid out [C][N][H][W]
// (channel-major, batch inside; see compute/README.md). A convolution with
// one group is a GEMM of its weights [Cout][Cin*kh*kw] with the unfolded
// input (im2col; a 1x1 stride-1 convolution uses the input itself), with
// bias and activation fused; grouped and depthwise convolutions run a direct
// kernel. Batch-norm is folded into the weights by the caller (fold_batch_norm).
#include <cstdint>
#include <span>
#include <vector>

#include "compute/activation.hpp"
#include "compute/gemm.hpp"
#include "compute/tensor.hpp"

namespace vkm {

class Context;
class Sequence;

struct Conv2dShape {
  uint32_t cin = 0, cout = 0, kh = 1, kw = 1;
  uint32_t sh = 1, sw = 1, ph = 0, pw = 0, dh = 1, dw = 1, groups = 1;
  // Bottom and right padding when it differs from the top and left (TFLite's
  // SAME padding puts the odd pixel there); -1 = symmetric.
  int32_t pb = -1, pr = -1;
  uint32_t pad_h() const { return ph + (pb < 0 ? ph : uint32_t(pb)); }
  uint32_t pad_w() const { return pw + (pr < 0 ? pw : uint32_t(pr)); }
  uint32_t out_h(uint32_t h) const { return (h + pad_h() - dh * (kh - 1) - 1) / sh + 1; }
  uint32_t out_w(uint32_t w) const { return (w + pad_w() - dw * (kw - 1) - 1) / sw + 1; }
};

// w' = w * gamma / sqrt(var + eps), b' = beta + (b - mean) * gamma / sqrt(var + eps).
void fold_batch_norm(std::vector<float>& weights, std::vector<float>& bias, uint32_t cout,
                     std::span<const float> gamma, std::span<const float> beta, std::span<const float> mean,
                     std::span<const float> var, float eps = 1e-5f);

class Conv2d {
 public:
  // weights [cout][cin/groups][kh][kw]; bias [cout] or empty. Activation::prelu
  // takes prelu_slopes [cout] and runs in the GEMM's epilogue (groups = 1).
  Conv2d(Context& context, const Gemm& gemm, Conv2dShape shape, std::span<const float> weights,
         std::span<const float> bias, Activation activation = Activation::none,
         std::span<const float> prelu_slopes = {});

  const Conv2dShape& shape() const { return shape_; }
  // Floats of scratch space record() needs for this input size (0: none).
  std::size_t scratch_floats(uint32_t n, uint32_t h, uint32_t w) const;
  // residual (same shape as the output) is added before the activation (GEMM path only).
  void record(Sequence& seq, const Tensor& input, const Tensor& output, uint32_t n, uint32_t h, uint32_t w,
              const Tensor* scratch, const Tensor* residual = nullptr) const;

 private:
  bool direct() const { return shape_.groups != 1; }
  bool pointwise() const;

  Context& ctx_;
  const Gemm& gemm_;
  Conv2dShape shape_;
  Activation activation_;
  Tensor weights_, bias_, slopes_;
  uint32_t unfolded_rows_ = 0;  // the GEMM's K: Cin*kh*kw, rounded up to 4 where the input is unfolded
};

enum class PoolMode : uint32_t { max = 0, average = 1, average_valid = 2 };

struct Pool2dShape {
  uint32_t kh = 1, kw = 1, sh = 1, sw = 1, ph = 0, pw = 0;
  PoolMode mode = PoolMode::max;
  int32_t pb = -1, pr = -1;  // bottom / right padding if not ph / pw
  uint32_t pad_h() const { return ph + (pb < 0 ? ph : uint32_t(pb)); }
  uint32_t pad_w() const { return pw + (pr < 0 ? pw : uint32_t(pr)); }
  uint32_t out_h(uint32_t h) const { return (h + pad_h() - kh) / sh + 1; }
  uint32_t out_w(uint32_t w) const { return (w + pad_w() - kw) / sw + 1; }
};

void record_pool2d(Context& ctx, Sequence& seq, const Tensor& input, const Tensor& output, uint32_t c, uint32_t n,
                   uint32_t h, uint32_t w, const Pool2dShape& shape);

}  // namespace vkm
