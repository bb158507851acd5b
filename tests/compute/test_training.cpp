// The training kernels (ReLU backward, MSE gradient, Adam step) against a CPU
// reference on awkward sizes, in place where the API allows it.
#include <gtest/gtest.h>

#include <cmath>

#include "compute/error.hpp"
#include "compute/sequence.hpp"
#include "compute/tensor.hpp"
#include "compute/training.hpp"
#include "tests/vulkan_test.hpp"

namespace vkm {
namespace {

class TrainingKernelTest : public test::VulkanTest, public ::testing::WithParamInterface<uint32_t> {};

TEST_P(TrainingKernelTest, ReluBackwardAndMseGradientMatchCpu) {
  const uint32_t n = GetParam();
  std::vector<float> g = test::random_floats(n, n), y = test::random_floats(n, n + 1), t = test::random_floats(n, n + 2);
  for (uint32_t i = 0; i < n; i += 3) y[i] = 0.f;  // a ReLU output of exactly zero passes nothing back
  Tensor tg = Tensor::from<float>(ctx(), g), ty = Tensor::from<float>(ctx(), y), tt = Tensor::from<float>(ctx(), t);
  Tensor masked = Tensor::of<float>(ctx(), n), mse = Tensor::of<float>(ctx(), n);
  Sequence seq(ctx());
  record_relu_backward(ctx(), seq, tg, ty, masked, n);
  record_mse_gradient(ctx(), seq, ty, tt, mse, n, 2 * n + 1);
  record_relu_backward(ctx(), seq, tg, ty, tg, n);  // in place
  seq.submit();
  const std::vector<float> m = masked.download<float>(), e = mse.download<float>(), in_place = tg.download<float>();
  for (uint32_t i = 0; i < n; ++i) {
    ASSERT_EQ(m[i], y[i] > 0 ? g[i] : 0.f) << i;
    ASSERT_EQ(in_place[i], m[i]) << i;
    ASSERT_NEAR(e[i], 2.f / float(2 * n + 1) * (y[i] - t[i]), 1e-7f) << i;
  }
}

TEST_P(TrainingKernelTest, AdamStepsMatchCpu) {
  const uint32_t n = GetParam();
  AdamSettings s;
  s.learning_rate = 0.01f;
  std::vector<float> w = test::random_floats(n, 3 * n), m(n, 0.f), v(n, 0.f);
  Tensor tw = Tensor::from<float>(ctx(), w), tgrad = Tensor::of<float>(ctx(), n), tm = Tensor::from<float>(ctx(), m),
         tv = Tensor::from<float>(ctx(), v), schedule = Tensor::of<float>(ctx(), 2);
  Sequence seq(ctx());
  record_adam_step(ctx(), seq, tw, tgrad, tm, tv, schedule, n, s);
  for (uint32_t t = 1; t <= 3; ++t) {
    const std::vector<float> g = test::random_floats(n, 7 * n + t, -2, 2);
    tgrad.upload<float>(g);
    schedule.upload<float>(adam_schedule(t, s));
    seq.submit();  // the same recorded step, with this step's schedule
    const double c1 = 1 - std::pow(double(s.beta1), t), c2 = 1 - std::pow(double(s.beta2), t);
    for (uint32_t i = 0; i < n; ++i) {
      m[i] = s.beta1 * m[i] + (1 - s.beta1) * g[i];
      v[i] = s.beta2 * v[i] + (1 - s.beta2) * g[i] * g[i];
      w[i] -= float(s.learning_rate * (m[i] / c1) / (std::sqrt(v[i] / c2) + s.epsilon));
    }
    const std::vector<float> got = tw.download<float>();
    for (uint32_t i = 0; i < n; ++i) ASSERT_NEAR(got[i], w[i], 1e-6f * (1 + std::abs(w[i]))) << "step " << t << " i " << i;
  }
  EXPECT_THROW(adam_schedule(0, s), Error);
}

INSTANTIATE_TEST_SUITE_P(Sizes, TrainingKernelTest, ::testing::Values(1u, 7u, 64u, 1000u, 70001u));

}  // namespace
}  // namespace vkm
