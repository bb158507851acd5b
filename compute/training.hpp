#pragma once
// The kernels that training adds to the forward ones (GEMM with fused bias
// and ReLU): back-propagation through a ReLU, the gradient of a mean squared
// error, and an Adam step. All are element-wise over n floats.
#include <array>
#include <cstdint>

namespace vkm {

class Context;
class Sequence;
class Tensor;

// grad_in = grad_out * (y > 0), y the ReLU's output. grad_in may alias grad_out.
void record_relu_backward(Context& ctx, Sequence& seq, const Tensor& grad_out, const Tensor& y, const Tensor& grad_in,
                          uint32_t n);
// grad = 2 (prediction - target) / mean_count.
void record_mse_gradient(Context& ctx, Sequence& seq, const Tensor& prediction, const Tensor& target,
                         const Tensor& grad, uint32_t n, uint32_t mean_count);

struct AdamSettings {
  float learning_rate = 1e-3f, beta1 = 0.9f, beta2 = 0.999f, epsilon = 1e-8f;
};
// The step-dependent part of Adam for step t (1-based): {lr_t, eps_t}, the
// two floats the `schedule` tensor of record_adam_step holds for that step.
std::array<float, 2> adam_schedule(uint32_t t, const AdamSettings& settings);
// An Adam step on `weights` with gradient `grad` and moments m, v (zero
// before the first step); `schedule` holds adam_schedule(t) when it runs.
void record_adam_step(Context& ctx, Sequence& seq, const Tensor& weights, const Tensor& grad, const Tensor& m,
                      const Tensor& v, const Tensor& schedule, uint32_t n, const AdamSettings& settings);

}  // namespace vkm
