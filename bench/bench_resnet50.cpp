// ResNet-50 forward (224 x 224) at batch 1 and 3 (a body and two hands) on
// the chosen Vulkan device, random weights. With --breakdown, one profiled
// run prints the time per block and per kernel from the device timestamps;
// --breakdown=convolutions per convolution.
// bench/resnet50_vs_torch.sh runs this next to PyTorch on the CPU.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <random>
#include <vector>

#include "compute/context.hpp"
#include "compute/sequence.hpp"
#include "compute/tensor_pool.hpp"
#include "models/resnet50.hpp"

namespace {

using namespace vkm;

// Random weights in the torchvision layout (batch-norm statistics near identity).
formats::StateDict random_weights() {
  formats::StateDict sd;
  std::mt19937 rng(5);
  std::normal_distribution<float> d(0, 0.02f);
  auto conv = [&](const std::string& name, int64_t cout, int64_t cin, int64_t k) {
    formats::TensorData t{"float32", {cout, cin, k, k}, std::vector<float>(std::size_t(cout * cin * k * k))};
    for (float& v : t.values) v = d(rng);
    sd[name + ".weight"] = t;
  };
  auto bn = [&](const std::string& name, int64_t c) {
    sd[name + ".weight"] = {"float32", {c}, std::vector<float>(std::size_t(c), 1.f)};
    sd[name + ".bias"] = {"float32", {c}, std::vector<float>(std::size_t(c), 0.f)};
    sd[name + ".running_mean"] = {"float32", {c}, std::vector<float>(std::size_t(c), 0.f)};
    sd[name + ".running_var"] = {"float32", {c}, std::vector<float>(std::size_t(c), 1.f)};
  };
  conv("conv1", 64, 3, 7);
  bn("bn1", 64);
  const int blocks[4] = {3, 4, 6, 3}, planes[4] = {64, 128, 256, 512};
  int64_t inplanes = 64;
  for (int l = 0; l < 4; ++l)
    for (int i = 0; i < blocks[l]; ++i) {
      std::string n = "layer" + std::to_string(l + 1) + "." + std::to_string(i);
      const int64_t p = planes[l];
      conv(n + ".conv1", p, inplanes, 1), bn(n + ".bn1", p);
      conv(n + ".conv2", p, p, 3), bn(n + ".bn2", p);
      conv(n + ".conv3", p * 4, p, 1), bn(n + ".bn3", p * 4);
      if (i == 0) conv(n + ".downsample.0", p * 4, inplanes, 1), bn(n + ".downsample.1", p * 4);
      inplanes = p * 4;
    }
  return sd;
}

struct Net {
  explicit Net(bool profile) {
    ContextOptions o;
    o.profile = profile;
    ctx = std::make_unique<Context>(o);
    gemm = std::make_unique<Gemm>(*ctx);
    resnet = std::make_unique<models::ResNet50>(*ctx, *gemm, random_weights());
  }
  std::unique_ptr<Context> ctx;
  std::unique_ptr<Gemm> gemm;
  std::unique_ptr<models::ResNet50> resnet;
};

Net& net() {
  static Net n(false);
  return n;
}

void resnet50(benchmark::State& state) {
  const uint32_t batch = uint32_t(state.range(0));
  Net& n = net();
  TensorPool pool(*n.ctx);
  Tensor input = Tensor::of<float>(*n.ctx, std::size_t(3) * batch * 224 * 224);
  Tensor features = Tensor::of<float>(*n.ctx, std::size_t(2048) * batch);
  Sequence seq(*n.ctx);
  n.resnet->record(seq, input, features, batch, 224, 224, pool);
  seq.submit();  // warm-up
  // The best and the median forward too, the statistics torch_resnet50.py
  // prints: this machine's speed drifts, and the mean carries its slow phases.
  std::vector<double> ms;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    seq.submit();
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
  }
  std::sort(ms.begin(), ms.end());
  state.counters["best_ms/image"] = ms.front() / batch;
  state.counters["median_ms/image"] = ms[ms.size() / 2] / batch;
  const double flops = 2 * n.resnet->macs(224, 224) * batch;
  state.counters["GFLOP/s"] = benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["ms/image"] = benchmark::Counter(batch * 1e-3, benchmark::Counter::kIsIterationInvariantRate |
                                                                    benchmark::Counter::kInvert);
  state.counters["activation_MiB"] = double(pool.total_bytes()) / (1 << 20);
}

// Per block ("layer1.0"), or per convolution ("layer1.0/conv2") with `each`.
void breakdown(uint32_t batch, bool each) {
  Net n(true);
  if (!n.ctx->profiling()) {
    std::printf("device has no timestamps\n");
    return;
  }
  TensorPool pool(*n.ctx);
  Tensor input = Tensor::of<float>(*n.ctx, std::size_t(3) * batch * 224 * 224);
  Tensor features = Tensor::of<float>(*n.ctx, std::size_t(2048) * batch);
  Sequence seq(*n.ctx);
  n.resnet->record(seq, input, features, batch, 224, 224, pool);
  seq.submit();
  const auto start = std::chrono::steady_clock::now();
  seq.submit();
  const double wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  std::map<std::string, double> per_layer;
  std::vector<std::string> order;
  double total = 0;
  for (const DispatchTime& t : seq.dispatch_times()) {
    const std::string label = each ? t.label : t.label.substr(0, t.label.find('/'));
    if (!per_layer.count(label)) order.push_back(label);
    per_layer[label] += t.ms;
    total += t.ms;
  }
  std::printf("ResNet-50 batch %u on %s: %.1f ms in kernels of %.1f ms submit to finish (%zu dispatches, %zu barriers, %.0f MiB activations)\n",
              batch, n.ctx->device().info().name.c_str(), total, wall_ms, seq.dispatch_count(), seq.barrier_count(),
              double(pool.total_bytes()) / (1 << 20));
  for (const std::string& l : order) std::printf("  %-20s %8.2f ms\n", l.c_str(), per_layer[l]);
  for (const KernelTime& k : seq.kernel_times())
    std::printf("  kernel %-12s %3d dispatches %8.2f ms (%.0f%%)\n", k.kernel.c_str(), k.dispatches, k.total_ms,
                100 * k.total_ms / total);
}

}  // namespace

BENCHMARK(resnet50)->Arg(1)->Arg(3)->Unit(benchmark::kMillisecond)->UseRealTime();

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--breakdown") == 0 || std::strcmp(argv[i], "--breakdown=convolutions") == 0) {
      breakdown(1, std::strcmp(argv[i], "--breakdown=convolutions") == 0);
      return 0;
    }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}
