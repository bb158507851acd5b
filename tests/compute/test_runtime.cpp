// Tensors, memory sub-allocation, sequences with automatic barriers, profiling.
#include <gtest/gtest.h>

#include <numeric>

#include "compute/elementwise.hpp"
#include "compute/error.hpp"
#include "compute/sequence.hpp"
#include "compute/tensor.hpp"
#include "tests/vulkan_test.hpp"

namespace vkm {
namespace {

class RuntimeTest : public test::VulkanTest {};

TEST_F(RuntimeTest, TensorRoundTrip) {
  std::vector<float> values = test::random_floats(1001, 1);
  Tensor t = Tensor::from<float>(ctx(), values);
  EXPECT_EQ(t.bytes(), values.size() * 4);
  EXPECT_EQ(t.download<float>(), values);
  std::vector<float> part = {1.f, 2.f, 3.f};
  t.upload<float>(part, 998);
  std::vector<float> back = t.download<float>();
  EXPECT_EQ(back[997], values[997]);
  EXPECT_EQ(back[998], 1.f);
  EXPECT_EQ(back[1000], 3.f);
}

TEST_F(RuntimeTest, OutOfRangeAccessIsAnError) {
  Tensor t = Tensor::of<float>(ctx(), 4);
  float buffer[8] = {};
  EXPECT_THROW(t.write(buffer, 32), Error);
  EXPECT_THROW(t.read(buffer, 4, 16), Error);
}

TEST_F(RuntimeTest, HundredsOfTensorsShareFewAllocations) {
  std::size_t blocks_before = ctx().memory().block_count();
  std::vector<Tensor> tensors;
  for (int i = 0; i < 500; ++i) tensors.push_back(Tensor::of<float>(ctx(), 1000 + i));
  EXPECT_LE(ctx().memory().block_count(), blocks_before + 1);
  VkDeviceSize used = ctx().memory().used_bytes();
  tensors.clear();
  EXPECT_LT(ctx().memory().used_bytes(), used);
  // Freed ranges coalesce: one large tensor fits where the small ones were.
  std::size_t blocks = ctx().memory().block_count();
  Tensor big = Tensor::of<float>(ctx(), 500 * 1000);
  EXPECT_EQ(ctx().memory().block_count(), blocks);
}

TEST_F(RuntimeTest, DependentDispatchesGetBarriersAutomatically) {
  // x <- x + 1 applied 20 times through ping-pong buffers: any missing barrier
  // would read a stale value on a parallel device.
  const uint32_t n = 10007;
  std::vector<float> zeros(n, 0.f), ones(n, 1.f);
  Tensor x = Tensor::from<float>(ctx(), zeros), y = Tensor::of<float>(ctx(), n);
  Tensor one = Tensor::from<float>(ctx(), ones);
  Sequence seq(ctx());
  for (int i = 0; i < 10; ++i) {
    record_add(ctx(), seq, x, one, y, n);
    record_add(ctx(), seq, y, one, x, n);
  }
  seq.submit();
  for (float v : x.download<float>()) ASSERT_EQ(v, 20.f);
  EXPECT_EQ(seq.barrier_count(), 19u);  // every dispatch reads the previous one's output
  // A re-submit runs the same commands again.
  seq.submit();
  EXPECT_EQ(x.download<float>()[n - 1], 40.f);
}

TEST_F(RuntimeTest, IndependentDispatchesNeedNoBarrier) {
  const uint32_t n = 999;
  std::vector<Tensor> outs;
  Tensor a = Tensor::from<float>(ctx(), test::random_floats(n, 2));
  Sequence seq(ctx());
  for (int i = 0; i < 4; ++i) outs.push_back(Tensor::of<float>(ctx(), n));
  for (Tensor& o : outs) record_activation(ctx(), seq, a, o, n, Activation::relu);
  // Write after read: overwriting `a` must wait for the four readers.
  record_add(ctx(), seq, outs[0], outs[1], a, n);
  seq.submit();
  EXPECT_EQ(seq.barrier_count(), 1u);
  std::vector<float> r0 = outs[0].download<float>(), ra = a.download<float>();
  for (uint32_t i = 0; i < n; ++i) ASSERT_FLOAT_EQ(ra[i], 2 * r0[i]);
}

TEST_F(RuntimeTest, CopiesAndFillsAreOrdered) {
  const uint32_t n = 300;
  Tensor a = Tensor::from<float>(ctx(), test::random_floats(n, 3));
  Tensor b = Tensor::of<float>(ctx(), n), c = Tensor::of<float>(ctx(), n);
  Sequence seq(ctx());
  seq.fill(b);
  record_add(ctx(), seq, a, b, c, n);   // c = a + 0
  seq.copy(c, b, n * 4);                // b = c
  record_add(ctx(), seq, b, c, a, n);   // a = 2 c
  seq.submit();
  std::vector<float> rc = c.download<float>(), ra = a.download<float>();
  for (uint32_t i = 0; i < n; ++i) ASSERT_FLOAT_EQ(ra[i], 2 * rc[i]);
}

TEST_F(RuntimeTest, FillsARangeOfATensor) {
  const uint32_t n = 301;
  const std::vector<float> x = test::random_floats(n, 5);
  Tensor a = Tensor::from<float>(ctx(), x);
  Sequence seq(ctx());
  seq.fill(a, 0, 40 * 4, 100 * 4);  // floats 40 .. 139
  seq.fill(a, 0x3f800000u, 250 * 4);  // 1.0 from float 250 to the end
  seq.fill(a, 0, n * 4, 0);  // nothing
  seq.submit();
  const std::vector<float> got = a.download<float>();
  for (uint32_t i = 0; i < n; ++i) ASSERT_EQ(got[i], i >= 250 ? 1.f : i >= 40 && i < 140 ? 0.f : x[i]) << i;
  Sequence bad(ctx());
  EXPECT_THROW(bad.fill(a, 0, 2), Error);                // not a multiple of 4
  EXPECT_THROW(bad.fill(a, 0, 300 * 4, 8 * 4), Error);   // past the end
}

TEST_F(RuntimeTest, TimestampsPerDispatchAndPerKernel) {
  if (!ctx().profiling()) GTEST_SKIP() << "device has no timestamps";
  const uint32_t n = 1 << 16;
  Tensor a = Tensor::from<float>(ctx(), test::random_floats(n, 4)), b = Tensor::of<float>(ctx(), n);
  Sequence seq(ctx());
  for (int i = 0; i < 300; ++i) record_activation(ctx(), seq, a, b, n, Activation::relu);  // > one query pool
  seq.submit();
  ASSERT_EQ(seq.dispatch_times().size(), 300u);
  auto per_kernel = seq.kernel_times();
  ASSERT_EQ(per_kernel.size(), 1u);
  EXPECT_EQ(per_kernel[0].kernel, "eltwise");
  EXPECT_EQ(per_kernel[0].dispatches, 300);
  EXPECT_GT(per_kernel[0].total_ms, 0.0);
}

TEST_F(RuntimeTest, BindingsAreChecked) {
  Tensor a = Tensor::of<float>(ctx(), 16), b = Tensor::of<float>(ctx(), 16);
  Sequence seq(ctx());
  struct Push {
    uint32_t n, op, activation;
  } push{16, 1, 0};
  Kernel& k = ctx().kernel("eltwise");
  EXPECT_THROW(seq.dispatch(k, {in(a), out(b)}, push, {1, 1, 1}, {64}), Error);  // 3 bindings needed
  EXPECT_THROW(seq.dispatch(k, {in(a), in(a, 0, 1024), out(b)}, push, {1, 1, 1}, {64}), Error);
  // A sub-range of a tensor can be bound at an aligned offset.
  const VkDeviceSize align = ctx().device().info().min_storage_buffer_offset_alignment;
  Tensor big = Tensor::of<float>(ctx(), align / 4 + 16);
  std::vector<float> v(align / 4 + 16);
  std::iota(v.begin(), v.end(), 0.f);
  big.upload<float>(v);
  seq.dispatch(k, {in(big, align, 64), in(big, align, 64), out(b)}, push, {1, 1, 1}, {64});
  seq.submit();
  EXPECT_EQ(b.download<float>()[3], 2 * v[align / 4 + 3]);
}

TEST_F(RuntimeTest, BindingLargerThanMaxStorageBufferRangeIsRefused) {
  VkDeviceSize limit = ctx().device().info().max_storage_buffer_range;
  if (limit > (VkDeviceSize(1) << 30)) GTEST_SKIP() << "limit too large to test cheaply";
  Tensor huge(ctx(), limit + 256);
  Tensor small = Tensor::of<float>(ctx(), 16);
  Sequence seq(ctx());
  struct Push {
    uint32_t n, op, activation;
  } push{16, 1, 0};
  EXPECT_THROW(seq.dispatch(ctx().kernel("eltwise"), {in(huge), in(small), out(small)}, push, {1, 1, 1}, {64}),
               Error);
  // Binding a part of it at an offset is fine.
  seq.dispatch(ctx().kernel("eltwise"), {in(huge, 256, 64), in(small), out(small)}, push, {1, 1, 1}, {64});
  seq.submit();
}

}  // namespace
}  // namespace vkm
