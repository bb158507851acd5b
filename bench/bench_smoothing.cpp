// The offline keypoint window's cost per point on this CPU: the robust
// Whittaker smoother (four reweighting passes) and the linear one, with the
// window and lambda of 10, 30 and 60 frames/s (9, 25 and 49 samples: +-0.4 s;
// lambda 0.17 scaled as fps^4, as KeypointWindow::for_fps). A person
// has 162 robustly smoothed points a frame (137 keypoints, 25 3D body
// points); the face mesh's 468 share one set of linear weights.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "host/smooth/whittaker.hpp"

namespace {

using namespace vkm::host::smooth;

struct Window {
  double lambda;
  std::vector<int> offsets;
  Eigen::VectorXd weights;
  Eigen::MatrixXd points;  // a walking keypoint with 2 px of noise
};

Window window(double fps) {
  Window w;
  w.lambda = 0.17 * std::pow(fps / 10, 4);
  const int samples = 2 * offline_half_window(fps) + 1;
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0, 2);
  for (int i = 0; i < samples; ++i) w.offsets.push_back(i - samples / 2);  // the argument: frames/s
  w.weights = Eigen::VectorXd::Constant(samples, 0.9);
  w.points.resize(samples, 2);
  for (int i = 0; i < samples; ++i) w.points.row(i) << 100 + 3 * i + noise(rng), 50 + noise(rng);
  return w;
}

void BM_RobustCentre(benchmark::State& state) {
  const Window w = window(double(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(robust_whittaker_centre(w.offsets, w.weights, w.lambda, w.points));
}
BENCHMARK(BM_RobustCentre)->Arg(10)->Arg(30)->Arg(60)->Unit(benchmark::kMicrosecond);

void BM_LinearCentreWeights(benchmark::State& state) {
  const Window w = window(double(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(whittaker_centre_weights(w.offsets, w.weights, w.lambda));
}
BENCHMARK(BM_LinearCentreWeights)->Arg(10)->Arg(30)->Arg(60)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
