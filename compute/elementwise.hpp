#pragma once
// Element-wise kernels on float tensors: out = act(a + b), out = act(a * b),
// out = act(a). `out` may alias `a` or `b`.
#include <cstdint>

#include "compute/activation.hpp"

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

}  // namespace vkm
