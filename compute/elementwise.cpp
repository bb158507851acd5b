#include "compute/elementwise.hpp"

#include <algorithm>

#include "compute/context.hpp"
#include "compute/error.hpp"
#include "compute/quotient.hpp"
#include "compute/sequence.hpp"
#include "compute/tensor.hpp"
#include "shaders/shader_ids.hpp"

namespace vkm {
namespace {

constexpr uint32_t kWorkgroup = 64;
enum Op : uint32_t { kCopy = 0, kAdd = 1, kMul = 2 };

void record_eltwise(Context& ctx, Sequence& seq, Op op, const Tensor& a, const Tensor& b, const Tensor& out,
                    uint32_t n, Activation activation) {
  if (n == 0) return;
  if (activation == Activation::prelu) throw Error("element-wise kernel: PReLU needs slopes (record_prelu)");
  uint64_t bytes = uint64_t(n) * 4;
  if (a.bytes() < bytes || out.bytes() < bytes || (op != kCopy && b.bytes() < bytes))
    throw Error("element-wise kernel: a tensor is smaller than the element count");
  struct Push {
    uint32_t n, op, activation;
  } push{n, op, static_cast<uint32_t>(activation)};
  const Groups groups = spread_groups(ctx.device().info(), n, kWorkgroup);
  // `out` may alias an input: bind it read-write then, so the barrier logic sees one buffer.
  bool aliased = out.buffer() == a.buffer() || out.buffer() == b.buffer();
  Binding result = aliased ? inout(out) : vkm::out(out);
  seq.dispatch(ctx.kernel(shaders::id::eltwise), {in(a), in(b), result}, push, groups, {kWorkgroup});
}

Binding texels_of(const Tensor& t) { return texels(t, 4); }

}  // namespace

void record_add(Context& ctx, Sequence& seq, const Tensor& a, const Tensor& b, const Tensor& out, uint32_t n,
                Activation activation) {
  record_eltwise(ctx, seq, kAdd, a, b, out, n, activation);
}

void record_mul(Context& ctx, Sequence& seq, const Tensor& a, const Tensor& b, const Tensor& out, uint32_t n,
                Activation activation) {
  record_eltwise(ctx, seq, kMul, a, b, out, n, activation);
}

void record_activation(Context& ctx, Sequence& seq, const Tensor& a, const Tensor& out, uint32_t n,
                       Activation activation) {
  record_eltwise(ctx, seq, kCopy, a, a, out, n, activation);
}

void record_eltwise_c4(Context& ctx, Sequence& seq, EltwiseOp op, const Tensor& a, const Tensor& b, const Tensor& out,
                       Chw shape, Activation activation, const Tensor* slopes) {
  const uint64_t plane = shape.pixels(), texels = uint64_t(shape.quads()) * plane;  // (a quad's plane holds every image)
  if (texels == 0) return;
  if (activation == Activation::sigmoid) throw Error("element-wise kernel (C4): sigmoid would make padding channels 0.5");
  if ((activation == Activation::prelu) != (slopes != nullptr)) throw Error("element-wise kernel (C4): PReLU takes slopes, and only PReLU");
  if (a.bytes() < texels * 16 || out.bytes() < texels * 16 || (op != EltwiseOp::copy && b.bytes() < texels * 16))
    throw Error("element-wise kernel (C4): a tensor is smaller than the image");
  if (slopes && slopes->bytes() < uint64_t(shape.quads()) * 16) throw Error("element-wise kernel (C4): too few slopes");
  if (out.buffer() == a.buffer() || out.buffer() == b.buffer()) throw Error("element-wise kernel (C4): the output aliases an input");
  // The kernel finds a texel's quad with a float division (shaders/quotient.glsl).
  if (texels >= kFloatQuotientLimit) throw Error("element-wise kernel (C4): more than 2^22 texels");
  struct Push {
    uint32_t texels, plane;
  } push{uint32_t(texels), uint32_t(plane)};
  seq.dispatch(ctx.kernel(shaders::id::eltwise_c4), {texels_of(a), texels_of(b), vkm::out(out), texels_of(slopes ? *slopes : a)},
               push, spread_groups(ctx.device().info(), texels, kWorkgroup), {uint32_t(op), uint32_t(activation)});
}

}  // namespace vkm
