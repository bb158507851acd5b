// GEMM throughput on the chosen Vulkan device, per kernel variant, next to
// Eigen's GEMM on the host CPU (both cores) in the same run.
//   square M=N=K in {256, 512, 1024, 2048}
//   ResNet-50's 1x1 convolutions at 224x224 input, NCHW: M=Cout, N=H*W, K=Cin
#include <benchmark/benchmark.h>

#include <Eigen/Dense>
#include <memory>
#include <string>
#include <vector>

#include "compute/context.hpp"
#include "compute/gemm.hpp"
#include "compute/sequence.hpp"
#include "compute/tensor.hpp"
#include "bench/random_floats.hpp"

namespace {

using vkm::GemmShape;

vkm::Context& context() {
  static auto ctx = std::make_unique<vkm::Context>();
  return *ctx;
}

struct Shape {
  std::string name;
  uint32_t M, N, K;
};

std::vector<float> random_floats(std::size_t n) { return vkm::bench::random_floats(n, 42); }

void set_flops(benchmark::State& state, const Shape& s) {
  state.counters["GFLOP/s"] =
      benchmark::Counter(2.0 * s.M * s.N * s.K * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}

void vulkan_gemm(benchmark::State& state, Shape s, std::string variant, bool panels) {
  vkm::Context& ctx = context();
  vkm::Gemm gemm(ctx, variant.empty() ? std::nullopt : std::optional(vkm::GemmVariant::parse(variant)));
  vkm::Tensor a = vkm::Tensor::from<float>(ctx, random_floats(size_t(s.M) * s.K));
  std::vector<float> b_values = random_floats(size_t(s.K) * s.N);
  uint32_t P = panels ? gemm.variant().panel_width() : 0;
  if (panels) b_values = vkm::pack_b_panels(b_values.data(), s.K, s.N, P);
  vkm::Tensor b = vkm::Tensor::from<float>(ctx, b_values);
  vkm::Tensor bias = vkm::Tensor::from<float>(ctx, random_floats(s.M));
  vkm::Tensor c = vkm::Tensor::of<float>(ctx, size_t(s.M) * s.N);
  vkm::Sequence seq(ctx);
  gemm.record(seq, a, b, &bias, c, {s.M, s.N, s.K, 0, 0, 0, P}, vkm::BiasMode::per_row, vkm::Activation::relu);
  seq.submit();  // warm-up: pipeline creation
  for (auto _ : state) seq.submit();
  set_flops(state, s);
  state.SetLabel(gemm.variant().describe() + (panels ? ", B in panels" : ""));
}

void eigen_gemm(benchmark::State& state, Shape s) {
  using M = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  Eigen::setNbThreads(2);
  M a = M::Random(s.M, s.K), b = M::Random(s.K, s.N), c(s.M, s.N);
  Eigen::VectorXf bias = Eigen::VectorXf::Random(s.M);
  for (auto _ : state) {
    c.noalias() = a * b;
    c = (c.colwise() + bias).cwiseMax(0.f);
    benchmark::DoNotOptimize(c.data());
  }
  set_flops(state, s);
  state.SetLabel("Eigen, " + std::to_string(Eigen::nbThreads()) + " threads");
}

std::vector<Shape> shapes() {
  return {
      {"square256", 256, 256, 256},
      {"square512", 512, 512, 512},
      {"square1024", 1024, 1024, 1024},
      {"square2048", 2048, 2048, 2048},
      {"res2_64x3136x256", 64, 3136, 256},
      {"res2_256x3136x64", 256, 3136, 64},
      {"res3_128x784x512", 128, 784, 512},
      {"res3_512x784x128", 512, 784, 128},
      {"res4_256x196x1024", 256, 196, 1024},
      {"res4_1024x196x256", 1024, 196, 256},
      {"res5_512x49x2048", 512, 49, 2048},
      {"res5_2048x49x512", 2048, 49, 512},
  };
}

std::vector<std::string> variants() {
  const vkm::DeviceInfo& d = context().device().info();
  std::vector<std::string> v = {""};  // the device's default
  if (d.kind == vkm::DeviceKind::cpu) {
    std::string s = std::to_string(d.subgroup_size);
    v.insert(v.end(), {"bcast:" + s + ":2:2", "bcast:" + s + ":4:2", "lanes:8:6:2", "tiled:16:16:4:16"});
  } else {
    v.insert(v.end(), {"tiled:8:8:4:16", "tiled:16:16:8:8"});
  }
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  for (const Shape& s : shapes()) {
    for (const std::string& v : variants()) {
      // The slowest variants on the largest square only cost time.
      if (s.M == 2048 && !v.empty()) continue;
      for (bool panels : {false, true}) {
        if (panels && s.M == 2048 && !v.empty()) continue;
        std::string name = "vulkan/" + s.name + "/" + (v.empty() ? "default" : v) + (panels ? "/panels" : "");
        benchmark::RegisterBenchmark(name.c_str(), vulkan_gemm, s, v, panels)
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime();
      }
    }
    benchmark::RegisterBenchmark(("eigen/" + s.name).c_str(), eigen_gemm, s)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}
