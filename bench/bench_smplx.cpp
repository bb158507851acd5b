// One SMPL-X forward pass (full model, pose correctives, 144 joints) at batch
// 1 and 64: Vulkan on the chosen device vs the CPU reference (Eigen, float
// and double), in the same run. Model: VKMOCAP_SMPLX_MODEL or the golden
// synthetic model in ../shared/golden/smplx (official layout and sizes).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <random>

#include "compute/context.hpp"
#include "smplx/forward.hpp"
#include "smplx/model.hpp"
#include "smplx/vulkan_forward.hpp"

namespace {

using namespace vkm::smplx;

const Model& model() {
  static Model m = [] {
    const char* env = std::getenv("VKMOCAP_SMPLX_MODEL");
    return load_model(env ? env : VKMOCAP_SOURCE_DIR "/../shared/golden/smplx/SMPLX_NEUTRAL.npz");
  }();
  return m;
}

template <class S>
Params<S> random_params(int batch) {
  Params<S> p = Params<S>::zeros(batch, 10, 10, 45);
  std::mt19937 rng(7);
  std::normal_distribution<S> pose(0, S(0.3)), shape(0, 1);
  for (auto* m : {&p.global_orient, &p.body_pose, &p.left_hand_pose, &p.right_hand_pose, &p.jaw_pose})
    for (Eigen::Index i = 0; i < m->size(); ++i) m->data()[i] = pose(rng);
  for (auto* m : {&p.betas, &p.expression})
    for (Eigen::Index i = 0; i < m->size(); ++i) m->data()[i] = shape(rng);
  return p;
}

ForwardOptions options() {
  ForwardOptions o;
  o.use_pca = false;
  o.use_face_contour = true;
  return o;
}

void per_body(benchmark::State& state, int batch) {
  state.counters["ms/body"] = benchmark::Counter(batch * 1e-3, benchmark::Counter::kIsIterationInvariantRate |
                                                                   benchmark::Counter::kInvert);
}

void vulkan(benchmark::State& state) {
  static auto ctx = std::make_unique<vkm::Context>();
  static ModelData<float> m = model().cast<float>();
  const int batch = int(state.range(0));
  VulkanForward forward(*ctx, m, options());
  Params<float> p = random_params<float>(batch);
  Output<float> out;
  forward.run(p);  // warm-up: pipelines and recording
  for (auto _ : state) {
    forward.run(p);
    forward.read_outputs(out, batch);
  }
  per_body(state, batch);
  if (forward.sequence()->profiling())
    for (const vkm::KernelTime& k : forward.sequence()->kernel_times())
      std::printf("  batch %d: %-18s %2d dispatch(es) %8.2f ms\n", batch, k.kernel.c_str(), k.dispatches, k.total_ms);
}

template <class S>
void cpu(benchmark::State& state) {
  static ModelData<S> m = model().cast<S>();
  const int batch = int(state.range(0));
  Params<S> p = random_params<S>(batch);
  for (auto _ : state) benchmark::DoNotOptimize(forward(m, p, options()));
  per_body(state, batch);
}

}  // namespace

BENCHMARK(vulkan)->Arg(1)->Arg(64)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(cpu<float>)->Arg(1)->Arg(64)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(cpu<double>)->Arg(1)->Arg(64)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
