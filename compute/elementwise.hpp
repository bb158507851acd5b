#pragma once
// Element-wise kernels on float tensors: out = act(a + b), out = act(a * b),
// out = act(a). `out` may alias `a` or `b`.
#include <cstdint>

#include "compute/activation.hpp"
#include "compute/layout_ops.hpp"

namespace vkm {

class Context;
class Sequence;
class Tensor;

void record_add(Context& ctx, Sequence& seq, const Tensor& a, const Tensor& b, const Tensor& out, uint32_t n,
                Activation activation = Activation::none);
void record_mul(Context& ctx, Sequence& seq, const Tensor& a, const Tensor& b, const Tensor& out, uint32_t n,
                Activation activation = Activation::none);
void record_activation(Context& ctx, Sequence& seq, const Tensor& a, const Tensor& out, uint32_t n,
                       Activation activation);

// The same on an image of `shape` in channel quads C4 = [ceil(c/4)][h][w][4]
// (compute/conv2d_c4.hpp), a texel at a time; Activation::prelu takes
// `slopes`, one per channel, four to a texel (zeros past c). Padding channels
// stay zero (0 + 0, 0 * 0; no sigmoid here, whose 0.5 would break that).
enum class EltwiseOp : uint32_t { copy = 0, add = 1, mul = 2 };
void record_eltwise_c4(Context& ctx, Sequence& seq, EltwiseOp op, const Tensor& a, const Tensor& b, const Tensor& out,
                       Chw shape, Activation activation, const Tensor* slopes = nullptr);

}  // namespace vkm
