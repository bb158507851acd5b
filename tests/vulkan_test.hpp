#pragma once
// Shared fixture for tests that run kernels: one Context for the whole test
// program, with the Khronos validation layer required (VKMOCAP_VALIDATION is
// set to "require" by CTest); any validation message fails the test.
#include <gtest/gtest.h>

#include <memory>
#include <random>
#include <vector>

#include "compute/context.hpp"

namespace vkm::test {

Context& shared_context();

class VulkanTest : public ::testing::Test {
 protected:
  void SetUp() override { shared_context().instance().clear_validation_messages(); }
  void TearDown() override {
    auto messages = shared_context().instance().validation_messages();
    EXPECT_TRUE(messages.empty()) << messages.size() << " validation message(s), first: "
                                  << (messages.empty() ? "" : messages.front());
  }
  Context& ctx() { return shared_context(); }
};

inline std::vector<float> random_floats(std::size_t n, uint32_t seed, float lo = -1.f, float hi = 1.f) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> dist(lo, hi);
  std::vector<float> v(n);
  for (float& x : v) x = dist(rng);
  return v;
}

}  // namespace vkm::test
