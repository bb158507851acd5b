#include "compute/training.hpp"

#include <cmath>

#include "compute/context.hpp"
#include "compute/error.hpp"
#include "compute/sequence.hpp"
#include "compute/tensor.hpp"
#include "shaders/shader_ids.hpp"

namespace vkm {
namespace {

constexpr uint32_t kWorkgroup = 64;

void need(const Tensor& t, uint32_t n, const char* what) {
  if (t.bytes() < uint64_t(n) * 4) throw Error(std::string(what) + ": a tensor is smaller than the element count");
}

}  // namespace

void record_relu_backward(Context& ctx, Sequence& seq, const Tensor& grad_out, const Tensor& y, const Tensor& grad_in,
                          uint32_t n) {
  if (n == 0) return;
  need(grad_out, n, "relu_backward"), need(y, n, "relu_backward"), need(grad_in, n, "relu_backward");
  struct Push {
    uint32_t n;
  } push{n};
  const bool aliased = grad_in.buffer() == grad_out.buffer();
  seq.dispatch(ctx.kernel(shaders::id::relu_backward), {in(grad_out), in(y), aliased ? inout(grad_in) : out(grad_in)},
               push, spread_groups(ctx.device().info(), n, kWorkgroup), {kWorkgroup});
}

void record_mse_gradient(Context& ctx, Sequence& seq, const Tensor& prediction, const Tensor& target,
                         const Tensor& grad, uint32_t n, uint32_t mean_count) {
  if (n == 0) return;
  if (mean_count == 0) throw Error("mse_gradient: the mean is over zero values");
  need(prediction, n, "mse_gradient"), need(target, n, "mse_gradient"), need(grad, n, "mse_gradient");
  struct Push {
    uint32_t n;
    float scale;
  } push{n, 2.f / float(mean_count)};
  seq.dispatch(ctx.kernel(shaders::id::mse_gradient), {in(prediction), in(target), out(grad)}, push,
               spread_groups(ctx.device().info(), n, kWorkgroup), {kWorkgroup});
}

std::array<float, 2> adam_schedule(uint32_t t, const AdamSettings& s) {
  if (t == 0) throw Error("adam_step: steps count from 1");
  const double c1 = 1 - std::pow(double(s.beta1), double(t)), c2 = 1 - std::pow(double(s.beta2), double(t));
  return {float(s.learning_rate * std::sqrt(c2) / c1), float(s.epsilon * std::sqrt(c2))};
}

void record_adam_step(Context& ctx, Sequence& seq, const Tensor& weights, const Tensor& grad, const Tensor& m,
                      const Tensor& v, const Tensor& schedule, uint32_t n, const AdamSettings& s) {
  if (n == 0) return;
  need(weights, n, "adam_step"), need(grad, n, "adam_step"), need(m, n, "adam_step"), need(v, n, "adam_step");
  need(schedule, 2, "adam_step");
  struct Push {
    uint32_t n;
    float b1, b2;
  } push{n, s.beta1, s.beta2};
  seq.dispatch(ctx.kernel(shaders::id::adam_step), {inout(weights), in(grad), inout(m), inout(v), in(schedule)}, push,
               spread_groups(ctx.device().info(), n, kWorkgroup), {kWorkgroup});
}

}  // namespace vkm
