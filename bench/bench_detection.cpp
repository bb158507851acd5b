// Built-in detection and optimisation on this machine: each MediaPipe model
// (one call on the golden messi5 input, reported with its MAC count), the
// whole detect stage on real frames, and the optimiser per person on
// synthetic keypoints. Models: data/mediapipe (setup fetches them).
#include <benchmark/benchmark.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <memory>
#include <random>
#include <string>

#include "compute/context.hpp"
#include "compute/gemm.hpp"
#include "host/fit/body_fitter.hpp"
#include "host/detect/holistic_detector.hpp"
#include "models/formats/npz.hpp"
#include "models/tflite/network.hpp"
#include "smplx/model.hpp"

namespace {

using namespace vkm;

Context& context() {
  static Context ctx;
  return ctx;
}
Gemm& gemm() {
  static Gemm g(context());
  return g;
}

void model_latency(benchmark::State& state, const std::string& name) {
  models::tflite::Network net(context(), gemm(), formats::tflite::read_tflite(VKMOCAP_SOURCE_DIR "/data/mediapipe/" + name + ".tflite"));
  const formats::NpzFile golden = formats::read_npz(VKMOCAP_SOURCE_DIR "/../shared/golden/mediapipe/" + name + "__messi5.npz");
  const formats::NpyArray& input = golden.at(net.model().tensor(net.model().inputs[0]).name);
  const std::vector<float> x(input.values.begin(), input.values.end());
  net.run({x});  // pipelines built
  for (auto _ : state) benchmark::DoNotOptimize(net.run({x}));
  state.counters["MMAC"] = net.macs() / 1e6;
  state.counters["GFLOP/s"] = benchmark::Counter(2 * net.macs() * double(state.iterations()) / 1e9, benchmark::Counter::kIsRate);
}

void detect_frame(benchmark::State& state, const std::string& file, bool video) {
  host::detect::HolisticDetector detector(context(), gemm(), {VKMOCAP_SOURCE_DIR "/data/mediapipe"});
  cv::Mat frame;
  if (video) cv::VideoCapture("/usr/share/doc/opencv-doc/examples/data/" + file).read(frame);
  else frame = cv::imread("/usr/share/doc/opencv-doc/examples/data/" + file);
  std::size_t people = detector.detect(frame, video).size();  // the first call also builds the pipelines
  for (auto _ : state) people = detector.detect(frame, video).size();
  state.counters["people"] = double(people);
}

void fit_person(benchmark::State& state) {
  static const smplx::Model model = smplx::load_model(VKMOCAP_SOURCE_DIR "/data/smplx_default.npz");
  host::fit::BodyFitter fitter(model);
  host::BodyParams truth{};
  truth.global_orient = {3.1f, 0.2f, 0};
  truth.body_pose.setZero(), truth.left_hand_pose.setZero(), truth.right_hand_pose.setZero(), truth.betas.setZero();
  truth.body_pose.segment<3>(15 * 3) = Eigen::Vector3f(0, 0, -0.7f);  // left shoulder down
  truth.body_pose.segment<3>(16 * 3) = Eigen::Vector3f(0, 0, 0.7f);
  truth.body_pose.segment<3>(17 * 3) = Eigen::Vector3f(0, -0.5f, 0);
  const auto points = fitter.project(truth, {300, 250, 250});
  host::fit::FitInput in;
  in.keypoints.resize(host::kOpenPoseKeypoints);
  for (int k = 0; k < points.rows(); ++k)
    in.keypoints[host::fit::BodyFitter::keypoint_index(k)] = {float(points(k, 0)), float(points(k, 1)), 0.9f};
  host::fit::FitResult r;
  for (auto _ : state) r = fitter.fit(in);
  state.counters["iterations"] = r.iterations;
  state.counters["error_px"] = r.stage2_error_px;
}

}  // namespace

BENCHMARK_CAPTURE(model_latency, pose_detection, std::string("pose_detection"))->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(model_latency, pose_landmark_lite, std::string("pose_landmark_lite"))->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(model_latency, pose_landmark_full, std::string("pose_landmark_full"))->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(model_latency, pose_landmark_heavy, std::string("pose_landmark_heavy"))->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(model_latency, palm_detection_full, std::string("palm_detection_full"))->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(model_latency, hand_landmark_full, std::string("hand_landmark_full"))->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(model_latency, face_detection_short_range, std::string("face_detection_short_range"))->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(model_latency, face_landmark, std::string("face_landmark"))->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(detect_frame, messi5_image, std::string("messi5.jpg"), false)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK_CAPTURE(detect_frame, vtest_tracked, std::string("vtest.avi"), true)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(5);
BENCHMARK(fit_person)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
