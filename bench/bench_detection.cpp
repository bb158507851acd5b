// Built-in detection and optimisation on this machine: each MediaPipe model
// (one call on the golden messi5 input, reported with its MAC count), the
// whole detect stage on real frames, and the optimiser per person on
// synthetic keypoints. Models: data/mediapipe (setup fetches them).
#include <cctype>
#include <benchmark/benchmark.h>

#include <chrono>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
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
namespace fmt = vkm::formats::tflite;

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

void detect_frame(benchmark::State& state, const std::string& file, bool video, int max_batch = 8) {
  host::detect::DetectorOptions options{VKMOCAP_SOURCE_DIR "/data/mediapipe"};
  options.max_batch = max_batch;
  host::detect::HolisticDetector detector(context(), gemm(), options);
  cv::Mat frame;
  if (video) cv::VideoCapture("/usr/share/doc/opencv-doc/examples/data/" + file).read(frame);
  else frame = cv::imread("/usr/share/doc/opencv-doc/examples/data/" + file);
  // The first calls also build the pipelines and, the second time a batch
  // size comes, its network (DetectorOptions::batch_after).
  std::size_t people = detector.detect(frame, video).size();
  people = detector.detect(frame, video).size();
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

// One model's time per TFLite operator kind and per kernel, from the device
// timestamps (bench_detection --kernels NAME [OUTPUT ...]: only those graph
// outputs computed, as the detector asks for the pose landmarks' 0 1 4).
int kernel_breakdown(const std::string& name, const std::vector<std::size_t>& outputs) {
  ContextOptions options;
  options.profile = true;
  Context ctx(options);
  if (!ctx.profiling()) {
    std::printf("device has no timestamps\n");
    return 1;
  }
  Gemm g(ctx);
  models::tflite::Network net(ctx, g, formats::tflite::read_tflite(VKMOCAP_SOURCE_DIR "/data/mediapipe/" + name + ".tflite"),
                              outputs);
  const std::vector<float> x(net.model().tensor(net.model().inputs[0]).elements(), 0.5f);
  net.run({x});  // pipelines built
  // The best of several calls, per dispatch (this machine's speed moves
  // between calls): VKMOCAP_BENCH_CALLS, 5 by default.
  const char* calls_env = std::getenv("VKMOCAP_BENCH_CALLS");
  const int calls = std::max(1, calls_env ? std::atoi(calls_env) : 5);
  double wall_ms = 1e300;
  std::vector<DispatchTime> best;
  for (int call = 0; call < calls; ++call) {
    const auto start = std::chrono::steady_clock::now();
    net.run({x});
    wall_ms = std::min(wall_ms, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
    const std::vector<DispatchTime> times = net.sequence().dispatch_times();
    if (best.empty()) best = times;
    for (std::size_t i = 0; i < times.size() && i < best.size(); ++i) best[i].ms = std::min(best[i].ms, times[i].ms);
  }
  std::map<std::string, double> per_op, per_kernel;
  std::map<std::string, int> count, kernel_count;
  double total = 0;
  const bool each = std::getenv("VKMOCAP_BENCH_EACH") != nullptr;
  for (const DispatchTime& t : best) {
    per_kernel[t.kernel] += t.ms, ++kernel_count[t.kernel];
    const std::string op = t.label.substr(0, t.label.find(' '));
    per_op[op] += t.ms, ++count[op], total += t.ms;
    if (each) {
      // The operator's input and output shapes (NHWC), its constant filter and fused activation.
      std::string shape;
      const std::size_t space = t.label.find(' ');
      if (space != std::string::npos && std::isdigit(static_cast<unsigned char>(t.label[space + 1]))) {
        const fmt::Operator& op = net.model().operators.at(std::stoul(t.label.substr(space + 1)));
        const auto dims = [&](int32_t tensor) {
          std::string d;
          for (int32_t v : net.model().tensor(tensor).shape) {
            if (!d.empty()) d += 'x';
            d += std::to_string(v);
          }
          return d;
        };
        if (!op.outputs.empty() && op.outputs[0] >= 0) shape = dims(op.outputs[0]);
        if (!op.inputs.empty() && op.inputs[0] >= 0) shape = dims(op.inputs[0]) + " -> " + shape;
        if (op.inputs.size() > 1 && op.inputs[1] >= 0 && net.model().tensor(op.inputs[1]).constant)
          shape += "  filter " + dims(op.inputs[1]);
        if (op.options.activation != fmt::Fused::none) shape += "  act " + std::to_string(int(op.options.activation));
      }
      std::printf("  %-22s %-24s %7.3f ms  %s\n", t.label.c_str(), t.kernel.c_str(), t.ms, shape.c_str());
    }
  }
  std::printf("%s on %s: %.1f ms in kernels, %.1f ms a call (best of %d; %zu dispatches, %.0f MMAC)\n", name.c_str(),
              ctx.device().info().name.c_str(), total, wall_ms, calls, net.sequence().dispatch_count(), net.macs() / 1e6);
  for (const auto& [op, ms] : per_op) std::printf("  op %-22s %4d dispatches %8.2f ms (%.0f%%)\n", op.c_str(), count[op], ms, 100 * ms / total);
  for (const auto& [kernel, ms] : per_kernel)
    std::printf("  kernel %-22s %4d dispatches %8.2f ms (%.0f%%)\n", kernel.c_str(), kernel_count[kernel], ms, 100 * ms / total);
  return 0;
}

// One model on n crops, as n calls of batch 1 and as one call of batch n,
// alternating round by round (bench_detection --batch NAME N [OUTPUT ...]):
// ms per crop, the best of VKMOCAP_BENCH_CALLS rounds (5) of each.
int batch_comparison(const std::string& name, std::size_t n, const std::vector<std::size_t>& outputs) {
  const std::string path = VKMOCAP_SOURCE_DIR "/data/mediapipe/" + name + ".tflite";
  const formats::tflite::Model model = formats::tflite::read_tflite(path);
  const auto layout = models::tflite::Network::layout_for(context());
  using clock = std::chrono::steady_clock;
  auto ms_since = [](clock::time_point start) { return std::chrono::duration<double, std::milli>(clock::now() - start).count(); };
  auto start = clock::now();
  models::tflite::Network one(context(), gemm(), model, outputs, layout);
  const double one_built = ms_since(start);
  start = clock::now();
  models::tflite::Network batch(one, uint32_t(n));  // sharing one's weights, as the detector's batches do
  const double batch_built = ms_since(start);
  // n different crops: the model's input range, varied per crop.
  std::vector<std::vector<float>> crops;
  std::vector<float> together;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> value(0.f, 1.f);
  for (std::size_t k = 0; k < n; ++k) {
    crops.emplace_back(model.tensor(model.inputs[0]).elements());
    for (float& v : crops.back()) v = value(rng);
    together.insert(together.end(), crops.back().begin(), crops.back().end());
  }
  start = clock::now();
  one.run({crops[0]});  // pipelines built
  const double one_first = ms_since(start);
  start = clock::now();
  batch.run({together});
  const double batch_first = ms_since(start);
  std::printf("%s: built in %.1f ms, first call %.1f ms; batch of %zu built in %.1f ms, first call %.1f ms\n", name.c_str(),
              one_built, one_first, n, batch_built, batch_first);
  const char* calls_env = std::getenv("VKMOCAP_BENCH_CALLS");
  const int rounds = std::max(1, calls_env ? std::atoi(calls_env) : 5);
  double separate = 1e300, batched = 1e300;
  for (int round = 0; round < rounds; ++round) {
    start = clock::now();
    for (const std::vector<float>& c : crops) one.run({c});
    separate = std::min(separate, std::chrono::duration<double, std::milli>(clock::now() - start).count());
    start = clock::now();
    batch.run({together});
    batched = std::min(batched, std::chrono::duration<double, std::milli>(clock::now() - start).count());
  }
  std::printf("%s on %s, %zu crops: %.2f ms a crop in %zu calls (%zu dispatches each), %.2f ms a crop in one batch "
              "(%zu dispatches; largest layer %.1f MB, %.1f MB a crop): %.2fx\n",
              name.c_str(), context().device().info().name.c_str(), n, separate / double(n), n,
              one.sequence().dispatch_count(), batched / double(n), batch.sequence().dispatch_count(),
              double(batch.largest_layer_bytes()) / 1e6, double(one.largest_layer_bytes()) / 1e6, separate / batched);
  return 0;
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
// The same frame with a network call per crop (no batches), for the side-by-side figure.
BENCHMARK_CAPTURE(detect_frame, messi5_image_unbatched, std::string("messi5.jpg"), false, 1)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK_CAPTURE(detect_frame, basketball1_image, std::string("basketball1.png"), false)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK_CAPTURE(detect_frame, basketball1_image_unbatched, std::string("basketball1.png"), false, 1)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK_CAPTURE(detect_frame, vtest_tracked, std::string("vtest.avi"), true)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(5);
BENCHMARK_CAPTURE(detect_frame, vtest_tracked_unbatched, std::string("vtest.avi"), true, 1)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(5);
BENCHMARK(fit_person)->Unit(benchmark::kMillisecond)->UseRealTime();
// A still person filmed by a still camera: one photo as FRAMES video frames
// at 30 frames/s, each with its own sensor noise (Gaussian, sigma 4 of 255,
// a fixed seed). The truth does not move, so every landmark's motion from
// frame to frame is the detector's noise: printed per variant, raw landmarks
// and MediaPipe's smoothing (bench_detection --still IMAGE FRAMES).
int still_person(const std::string& image, int frames) {
  const cv::Mat photo = cv::imread(image);
  if (photo.empty()) return std::fprintf(stderr, "cannot read %s\n", image.c_str()), 1;
  for (bool smoothed : {false, true}) {
    host::detect::DetectorOptions options{VKMOCAP_SOURCE_DIR "/data/mediapipe"};
    options.smooth_landmarks = smoothed;
    host::detect::HolisticDetector detector(context(), gemm(), options);
    std::mt19937 random(7);
    std::vector<double> motion, hand_motion, face_motion;
    std::vector<host::detect::Landmark> last, last_hand, last_face;
    double height = 0;
    for (int f = 0; f < frames; ++f) {
      cv::Mat noise(photo.size(), CV_32FC3), frame;
      cv::theRNG().state = random();  // (cv::randn draws from OpenCV's generator)
      cv::randn(noise, 0, 4);
      photo.convertTo(frame, CV_32FC3);
      frame += noise;
      frame.convertTo(frame, CV_8UC3);
      const std::vector<host::detect::PersonLandmarks> people = detector.detect(frame, true, f / 30.0);
      if (people.empty()) continue;
      const std::vector<host::detect::Landmark>& body = people[0].body;
      double y0 = body[0].y, y1 = y0;
      for (const auto& l : body) y0 = std::min(y0, l.y), y1 = std::max(y1, l.y);
      height = y1 - y0;
      // (a hand or face counts only between two frames that both found it)
      const std::vector<host::detect::Landmark> hand =
          people[0].right_hand.found ? people[0].right_hand.points : std::vector<host::detect::Landmark>{};
      if (f >= 5 && last.size() == body.size())  // after the filters' first frames
        for (std::size_t k = 0; k < body.size(); ++k) motion.push_back(std::hypot(body[k].x - last[k].x, body[k].y - last[k].y));
      if (f >= 5 && !hand.empty() && last_hand.size() == hand.size())
        for (std::size_t k = 0; k < hand.size(); ++k)
          hand_motion.push_back(std::hypot(hand[k].x - last_hand[k].x, hand[k].y - last_hand[k].y));
      const std::vector<host::detect::Landmark> face =
          people[0].face.found ? people[0].face.points : std::vector<host::detect::Landmark>{};
      if (f >= 5 && !face.empty() && last_face.size() == face.size())
        for (std::size_t k = 0; k < face.size(); ++k)
          face_motion.push_back(std::hypot(face[k].x - last_face[k].x, face[k].y - last_face[k].y));
      last = body, last_hand = hand, last_face = face;
    }
    auto mean = [](const std::vector<double>& v) {
      double s = 0;
      for (double x : v) s += x;
      return v.empty() ? 0.0 : s / double(v.size());
    };
    std::printf("%-9s body landmarks move %.2f px a frame (%.3f%% of the %.0f px body), the right hand's %.2f px, "
                "the face mesh's %.2f px\n",
                smoothed ? "smoothed" : "raw", mean(motion), 100 * mean(motion) / std::max(height, 1.0), height,
                mean(hand_motion), mean(face_motion));
  }
  return 0;
}

int main(int argc, char** argv) {
  if (argc >= 3 && std::strcmp(argv[1], "--kernels") == 0) {
    std::vector<std::size_t> outputs;
    for (int i = 3; i < argc; ++i) outputs.push_back(std::stoul(argv[i]));
    return kernel_breakdown(argv[2], outputs);
  }
  if (argc >= 4 && std::strcmp(argv[1], "--batch") == 0) {
    std::vector<std::size_t> outputs;
    for (int i = 4; i < argc; ++i) outputs.push_back(std::stoul(argv[i]));
    return batch_comparison(argv[2], std::stoul(argv[3]), outputs);
  }
  if (argc >= 4 && std::strcmp(argv[1], "--still") == 0) return still_person(argv[2], std::stoi(argv[3]));
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
