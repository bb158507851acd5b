// conv_c4 alone on the convolution shapes of ResNet-50 at batch 1 (224 x 224
// input) and the pose detector's expanding 1x1 layers, each with random weights, to compare kernel variants shape by shape
// (bench/README.md). The tile is the device's default; VKMOCAP_CONV_C4=S:R:TN
// overrides it. One Sequence records the convolution `repeat` times.
#include <benchmark/benchmark.h>

#include <memory>

#include "compute/context.hpp"
#include "compute/conv2d_c4.hpp"
#include "compute/sequence.hpp"
#include "bench/random_floats.hpp"

namespace {

using namespace vkm;

Context& context() {
  static Context ctx;
  return ctx;
}

using bench::random_floats;

// args: cin, cout, kernel, stride, input size, residual
void conv_c4(benchmark::State& state) {
  const uint32_t cin = uint32_t(state.range(0)), cout = uint32_t(state.range(1)), k = uint32_t(state.range(2)),
                 stride = uint32_t(state.range(3)), size = uint32_t(state.range(4));
  const bool residual = state.range(5) != 0;
  Context& ctx = context();
  if (!ctx.device().info().runs_shuffle_kernels()) {
    state.SkipWithError("device has no one-subgroup shuffle kernels");
    return;
  }
  const Conv2dShape s{cin, cout, k, k, stride, stride, k / 2, k / 2};
  const Conv2dC4 conv(ctx, s, random_floats(std::size_t(cout) * cin * k * k, 1), random_floats(cout, 2),
                      Activation::relu, ConvC4Tile::for_device(ctx.device().info()));
  const uint32_t out = s.out_h(size);
  const std::size_t out_floats = std::size_t(cout) * out * out;
  Tensor x = Tensor::from<float>(ctx, random_floats(std::size_t(cin) * size * size, 3));
  Tensor r = Tensor::from<float>(ctx, random_floats(out_floats, 4));
  Tensor y = Tensor::of<float>(ctx, out_floats);
  constexpr int repeat = 10;
  Sequence seq(ctx);
  for (int i = 0; i < repeat; ++i) conv.record(seq, x, y, 1, size, size, residual ? &r : nullptr);
  seq.submit();  // warm-up
  for (auto _ : state) seq.submit();
  const double flops = 2.0 * cout * cin * k * k * out * out * repeat;
  state.counters["GFLOP/s"] = benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["ms/conv"] =
      benchmark::Counter(repeat * 1e-3, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

}  // namespace

// layer1..4 3x3 (conv2), the expanding 1x1 with residual (conv3), a reducing 1x1 (conv1), the stem.
BENCHMARK(conv_c4)
    ->ArgNames({"cin", "cout", "k", "stride", "size", "res"})
    ->Args({64, 64, 3, 1, 56, 0})
    ->Args({256, 256, 3, 1, 14, 0})
    ->Args({512, 512, 3, 1, 7, 0})
    ->Args({64, 256, 1, 1, 56, 1})
    ->Args({128, 512, 1, 1, 28, 1})
    ->Args({256, 1024, 1, 1, 14, 1})
    ->Args({512, 2048, 1, 1, 7, 1})
    ->Args({256, 64, 1, 1, 56, 0})
    ->Args({1024, 256, 1, 1, 14, 0})
    ->Args({2048, 512, 1, 1, 7, 0})
    ->Args({1024, 2048, 1, 2, 14, 0})
    ->Args({4, 64, 7, 2, 224, 0})
    ->Args({4, 256, 1, 1, 56, 0})
    ->Args({4, 256, 1, 1, 56, 1})
    ->Args({16, 64, 1, 1, 112, 0})   // the pose detector (BlazePose) expanding 1x1 layers
    ->Args({24, 144, 1, 1, 56, 0})
    ->Args({4, 4, 1, 1, 2, 0})  // next to no work: what a dispatch costs by itself (its barrier, the threads' hand-offs)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

BENCHMARK_MAIN();
