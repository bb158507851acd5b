// The face stage's cost per face on this CPU: one Ceres fit of head, jaw and
// expression to OpenPose's 68 face points with a landmark, or to MediaPipe's
// 468 face-mesh points (1 px noise), from a neutral face, for the generated
// default model and, where given in VKMOCAP_SMPLX, another model file (the
// golden or official SMPL-X); the eye fit from both irises (0.2 px noise);
// and the mesh's registration onto a model (once per run). The frame-time
// share is in the `run --profile` line ("face").
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <string>
#include <utility>
#include <vector>
#include <random>

#include "host/face/eye_fitter.hpp"
#include "host/face/face_fitter.hpp"
#include "models/formats/face_geometry.hpp"
#include "smplx/model.hpp"

namespace {

using namespace vkm;

struct Case {
  host::BodyParams start;
  host::fit::Camera camera{1400, 640, 900};
  std::vector<host::Keypoint> points, mesh;
};

const formats::CanonicalFaceMesh& canonical_mesh() {
  static const formats::CanonicalFaceMesh m = formats::read_canonical_face_mesh(
      std::string(VKMOCAP_SOURCE_DIR "/data/mediapipe/") + formats::kCanonicalFaceMeshFile);
  return m;
}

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
  if (fitter.points().has_mesh()) {
    const auto m = fitter.project_mesh(truth, c.camera);
    for (int k = 0; k < m.rows(); ++k) c.mesh.push_back({float(m(k, 0) + n(rng)), float(m(k, 1) + n(rng)), 0.9f});
  }
  return c;
}

void face_fit(benchmark::State& state, const std::string& path, bool mesh) {
  const smplx::Model m = smplx::load_model(path);
  const host::face::FaceFitter fitter(m, {}, mesh ? &canonical_mesh() : nullptr);
  std::vector<Case> cases;
  for (int i = 0; i < 8; ++i) cases.push_back(make_case(fitter, i));
  std::size_t i = 0;
  double error = 0, iterations = 0;
  for (auto _ : state) {
    const Case& c = cases[i++ % cases.size()];
    const host::face::FaceFit f = fitter.fit(c.start, c.camera, c.points, c.mesh);
    error += f.error_px, iterations += f.iterations;
    benchmark::DoNotOptimize(f);
  }
  state.counters["error_px"] = error / double(state.iterations());
  state.counters["solver_iterations"] = iterations / double(state.iterations());
}

// Both eyes turned at random under a turned head, seen as iris centres and
// edges (8 px across) beside fixed eye corners.
void eye_fit(benchmark::State& state, const std::string& path) {
  const smplx::Model m = smplx::load_model(path);
  const host::face::EyeFitter fitter(m);
  struct EyeCase {
    host::BodyParams body;
    std::vector<host::Keypoint> iris, mesh;
  };
  const host::fit::Camera camera(4000, 320, 240);
  std::vector<EyeCase> cases;
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(-0.4f, 0.4f);
  std::normal_distribution<double> noise(0, 0.2);
  for (int i = 0; i < 8; ++i) {
    EyeCase c;
    c.body.global_orient = Eigen::Vector3f(float(M_PI), 0, 0);
    c.body.body_pose.segment<3>(3 * (smplx::kHead - 1)) = Eigen::Vector3f(0.5f * u(rng), 0.5f * u(rng), 0);
    host::BodyParams truth = c.body;
    truth.reye_pose = Eigen::Vector3f(u(rng), u(rng), 0), truth.leye_pose = Eigen::Vector3f(u(rng), u(rng), 0);
    const auto offsets = fitter.iris_offsets(truth, camera);
    c.mesh.assign(host::kFaceMeshKeypoints, host::Keypoint{0, 0, 0.9f});
    const int corners[2][2] = {{33, 133}, {362, 263}};
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector2d middle(400 + 70 * k, 300);
      c.mesh[std::size_t(corners[k][0])] = {float(middle.x() - 15), float(middle.y()), 0.9f};
      c.mesh[std::size_t(corners[k][1])] = {float(middle.x() + 15), float(middle.y()), 0.9f};
      const Eigen::Vector2d centre = middle + offsets[std::size_t(k)] + Eigen::Vector2d(noise(rng), noise(rng));
      c.iris.push_back({float(centre.x()), float(centre.y()), 0.9f});
      for (const auto& [dx, dy] : {std::pair{4.0, 0.0}, {0.0, -4.0}, {-4.0, 0.0}, {0.0, 4.0}})
        c.iris.push_back({float(centre.x() + dx), float(centre.y() + dy), 0.9f});
    }
    cases.push_back(std::move(c));
  }
  std::size_t i = 0;
  double error = 0;
  for (auto _ : state) {
    const EyeCase& c = cases[i++ % cases.size()];
    const host::face::EyeFit f = fitter.fit(c.body, camera, c.iris, c.mesh);
    error += f.error_px;
    benchmark::DoNotOptimize(f);
  }
  state.counters["error_px"] = error / double(state.iterations());
}

void mesh_registration(benchmark::State& state, const std::string& path) {
  const smplx::Model m = smplx::load_model(path);
  for (auto _ : state) benchmark::DoNotOptimize(host::face::register_face_mesh(m, canonical_mesh()));
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::pair<std::string, std::string>> models = {{"default_model", VKMOCAP_SOURCE_DIR "/data/smplx_default.npz"}};
  if (const char* other = std::getenv("VKMOCAP_SMPLX")) models.emplace_back("VKMOCAP_SMPLX", other);
  for (const auto& [name, path] : models) {
    benchmark::RegisterBenchmark(("face_fit_68/" + name).c_str(), face_fit, path, false)->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("face_fit_468/" + name).c_str(), face_fit, path, true)->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("eye_fit/" + name).c_str(), eye_fit, path)->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("mesh_registration/" + name).c_str(), mesh_registration, path)->Unit(benchmark::kMillisecond);
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
}
