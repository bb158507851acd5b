// The face stage's cost per face on this CPU: one Ceres fit of head, jaw and
// expression to OpenPose's 68 face points with a landmark (1 px noise), from
// a neutral face, for the generated default model and, where given in
// VKMOCAP_SMPLX, another model file (the golden or official SMPL-X). The
// frame-time share is in the `run --profile` line ("face").
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <random>

#include "host/face/face_fitter.hpp"
#include "smplx/model.hpp"

namespace {

using namespace vkm;

struct Case {
  host::BodyParams start;
  host::fit::Camera camera{1400, 640, 900};
  std::vector<host::Keypoint> points;
};

Case make_case(const host::face::FaceFitter& fitter, int seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> n(0, 1);
  Case c;
  host::BodyParams truth;
  truth.global_orient = Eigen::Vector3f(float(M_PI), 0, 0);
  truth.body_pose.setZero(), truth.body_pose_72.setZero(), truth.betas.setZero();
  truth.left_hand_pose.setZero(), truth.right_hand_pose.setZero();
  truth.left_wrist_local.setIdentity(), truth.right_wrist_local.setIdentity();
  c.start = truth;
  truth.body_pose.segment<3>(3 * (smplx::kHead - 1)) = Eigen::Vector3f(0.1f * n(rng), 0.3f * n(rng), 0.05f * n(rng));
  truth.jaw_pose = Eigen::Vector3f(0.2f, 0, 0);
  truth.expression = 0.8f * Eigen::Matrix<float, 10, 1>::NullaryExpr([&] { return n(rng); });
  const auto l = fitter.project(truth, c.camera);
  c.points.resize(70);
  for (int k = 0; k < host::face::kFacePoints; ++k)
    c.points[k] = {float(l(k, 0) + n(rng)), float(l(k, 1) + n(rng)), 0.9f};
  return c;
}

void face_fit(benchmark::State& state, const std::string& path) {
  const smplx::Model m = smplx::load_model(path);
  const host::face::FaceFitter fitter(m);
  std::vector<Case> cases;
  for (int i = 0; i < 8; ++i) cases.push_back(make_case(fitter, i));
  std::size_t i = 0;
  double error = 0, iterations = 0;
  for (auto _ : state) {
    const Case& c = cases[i++ % cases.size()];
    const host::face::FaceFit f = fitter.fit(c.start, c.camera, c.points);
    error += f.error_px, iterations += f.iterations;
    benchmark::DoNotOptimize(f);
  }
  state.counters["error_px"] = error / double(state.iterations());
  state.counters["solver_iterations"] = iterations / double(state.iterations());
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::RegisterBenchmark("face_fit/default_model", face_fit, VKMOCAP_SOURCE_DIR "/data/smplx_default.npz")
      ->Unit(benchmark::kMillisecond);
  if (const char* other = std::getenv("VKMOCAP_SMPLX"))
    benchmark::RegisterBenchmark("face_fit/VKMOCAP_SMPLX", face_fit, std::string(other))->Unit(benchmark::kMillisecond);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
}
