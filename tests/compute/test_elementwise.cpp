// Element-wise kernels against a CPU reference, including in-place use.
#include <gtest/gtest.h>

#include "compute/elementwise.hpp"
#include "compute/sequence.hpp"
#include "compute/tensor.hpp"
#include "tests/vulkan_test.hpp"

namespace vkm {
namespace {

class ElementwiseTest : public test::VulkanTest, public ::testing::WithParamInterface<uint32_t> {};

TEST_P(ElementwiseTest, AddMulReluMatchCpu) {
  const uint32_t n = GetParam();
  std::vector<float> a = test::random_floats(n, n, -8, 8), b = test::random_floats(n, n + 1, -8, 8);
  Tensor ta = Tensor::from<float>(ctx(), a), tb = Tensor::from<float>(ctx(), b);
  Tensor sum = Tensor::of<float>(ctx(), n), prod = Tensor::of<float>(ctx(), n), r6 = Tensor::of<float>(ctx(), n);
  Sequence seq(ctx());
  record_add(ctx(), seq, ta, tb, sum, n, Activation::relu);
  record_mul(ctx(), seq, ta, tb, prod, n);
  record_activation(ctx(), seq, ta, r6, n, Activation::relu6);
  record_add(ctx(), seq, ta, tb, ta, n);  // in place
  seq.submit();
  std::vector<float> s = sum.download<float>(), p = prod.download<float>(), r = r6.download<float>(),
                     in_place = ta.download<float>();
  for (uint32_t i = 0; i < n; ++i) {
    ASSERT_EQ(s[i], std::max(a[i] + b[i], 0.f));
    ASSERT_EQ(p[i], a[i] * b[i]);
    ASSERT_EQ(r[i], std::clamp(a[i], 0.f, 6.f));
    ASSERT_EQ(in_place[i], a[i] + b[i]);
  }
}

INSTANTIATE_TEST_SUITE_P(Sizes, ElementwiseTest, ::testing::Values(1u, 63u, 65u, 1000u, 100003u));

}  // namespace
}  // namespace vkm
