#include "compute/elementwise.hpp"

#include <algorithm>

#include "compute/context.hpp"
#include "compute/error.hpp"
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

}  // namespace vkm
