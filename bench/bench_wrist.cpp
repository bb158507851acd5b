// FM-WI's cost against FM-OPT's on this machine: the wrist network's six
// layers on the device for a batch of arms (one submit), the whole FM-WI step
// per arm (the arm's input from the body's kinematics, the network, the
// wrist's recomputed local rotation), and the whole-body optimiser per
// person for comparison. Weights: data/wrist_default.npz (setup trains them).
#include <benchmark/benchmark.h>

#include <random>

#include "compute/context.hpp"
#include "compute/sequence.hpp"
#include "host/fit/body_fitter.hpp"
#include "host/integrate/wrist_training.hpp"
#include "smplx/model.hpp"

namespace {

using namespace vkm;

Context& context() {
  static Context ctx;
  return ctx;
}

const smplx::Model& model() {
  static const smplx::Model m = smplx::load_model(VKMOCAP_SOURCE_DIR "/data/smplx_default.npz");
  return m;
}

host::integrate::WristNetwork& network() {
  static host::integrate::WristNetwork net(context(), model(), VKMOCAP_SOURCE_DIR "/data/wrist_default.npz");
  return net;
}

void mlp_batch(benchmark::State& state) {
  const Eigen::Index arms = state.range(0);
  models::Mlp mlp(context(), models::MlpWeights::load(VKMOCAP_SOURCE_DIR "/data/wrist_default.npz"));
  const models::MatrixRF x = models::MatrixRF::Random(arms, 8);
  mlp.run(x);  // pipelines built, sequence recorded
  for (auto _ : state) benchmark::DoNotOptimize(mlp.run(x));
  state.counters["arms"] = double(arms);
  // With VKMOCAP_PROFILE=1: the device time of the last call, per kernel.
  for (const KernelTime& k : mlp.sequence().kernel_times()) state.counters[k.kernel + "_ms"] = k.total_ms;
}

void wrist_step(benchmark::State& state) {
  const std::size_t arms = std::size_t(state.range(0));
  std::mt19937 rng(3);
  std::vector<host::integrate::WristQuery> queries;
  for (std::size_t i = 0; i < arms; ++i) {
    const host::BodyParams b = host::integrate::sample_body(rng);
    const host::fit::Camera camera(100, 112, 112);
    queries.push_back({b, camera, smplx::Side::right, network().arms().wrist(b, camera, smplx::Side::right) + Eigen::Vector2d(15, -10)});
  }
  network().apply(queries);
  for (auto _ : state) benchmark::DoNotOptimize(network().apply(queries));
  state.counters["arms"] = double(arms);
  state.counters["ms_per_arm"] = benchmark::Counter(double(arms), benchmark::Counter::kIsIterationInvariantRate |
                                                                      benchmark::Counter::kInvert);
}

void optimise_person(benchmark::State& state) {
  host::fit::BodyFitter fitter(model());
  host::BodyParams truth{};
  truth.global_orient = {3.1f, 0.2f, 0};
  truth.body_pose.setZero(), truth.left_hand_pose.setZero(), truth.right_hand_pose.setZero(), truth.betas.setZero();
  truth.body_pose.segment<3>(15 * 3) = Eigen::Vector3f(0, 0, -0.7f);
  truth.body_pose.segment<3>(16 * 3) = Eigen::Vector3f(0, 0, 0.7f);
  const auto points = fitter.project(truth, {300, 250, 250});
  host::fit::FitInput in;
  in.keypoints.resize(host::kOpenPoseKeypoints);
  for (int k = 0; k < points.rows(); ++k)
    in.keypoints[host::fit::BodyFitter::keypoint_index(k)] = {float(points(k, 0)), float(points(k, 1)), 0.9f};
  for (auto _ : state) benchmark::DoNotOptimize(fitter.fit(in));
}

}  // namespace

BENCHMARK(mlp_batch)->Arg(2)->Arg(16)->Arg(64)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(wrist_step)->Arg(2)->Arg(16)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(optimise_person)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
