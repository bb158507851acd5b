// `vkmocap detect`: built-in detection (MediaPipe's models on the Vulkan
// engine) over an image, a folder, a video or a webcam, writing OpenPose JSON
// per frame (<frame>_keypoints.json, what `vkmocap run --keypoints` reads)
// and a drawn skeleton overlay (PNG per frame, MP4 for videos).

#include <chrono>
#include <filesystem>
#include <iomanip>
#include <iostream>

#include "compute/context.hpp"
#include "host/cli/commands.hpp"
#include "host/cli/context_options.hpp"
#include "host/cli/detector_options.hpp"
#include "host/cli/profiles.hpp"
#include "host/cli/interrupt.hpp"
#include "host/io/frame_source.hpp"
#include "host/detect/holistic_detector.hpp"
#include "host/io/overlay_writer.hpp"
#include "host/detect/openpose_keypoints.hpp"
#include "host/io/keypoints_writer.hpp"
#include "host/io/usage_error.hpp"
#include "host/stage_timer.hpp"
#include "host/render/skeleton_overlay.hpp"

namespace vkm::cli {
namespace {

namespace fs = std::filesystem;

struct DetectArgs {
  std::string input, out = "out/detect";
  int start_frame = 0, end_frame = -1;
  host::detect::DetectorOptions detector;
  bool no_tiles = false, no_overlay = false, profile = false;
};

int run_detect(const GlobalOptions& global, const DetectArgs& a) {
  host::io::FrameSource source(a.input, a.start_frame, a.end_frame);
  host::io::make_output_folder(a.out);
  Context ctx(context_options(global));
  Gemm gemm(ctx);
  host::detect::DetectorOptions options = a.detector;
  options.tiles = !a.no_tiles;
  host::detect::HolisticDetector detector(ctx, gemm, options);
  host::io::KeypointsWriter keypoints(a.out);
  std::unique_ptr<host::io::OverlayWriter> overlay;
  if (!a.no_overlay)
    overlay = std::make_unique<host::io::OverlayWriter>(
        a.out, source, [](const host::FrameResult& f) { return host::render::draw_skeletons(f.image, f.detections); });
  host::StageTimer timer;
  int frames = 0;
  const auto start = std::chrono::steady_clock::now();
  InterruptGuard interrupt;
  while (!InterruptGuard::received()) {
    std::optional<host::io::Frame> frame = source.next();
    if (!frame) break;
    host::FrameResult result;
    result.index = frame->index;
    result.name = frame->name;
    result.image = frame->image;
    {
      host::ScopedStage s(timer, "detect");
      result.detections = host::detect::person_detections(detector.detect(frame->image, source.is_video(), frame->seconds));
    }
    keypoints.write(result);
    if (overlay) overlay->write(result);
    ++frames;
    if (a.profile)
      std::cerr << std::fixed << std::setprecision(1) << "frame " << frame->name << ": " << result.detections.size()
                << " people, " << timer.last("detect") << " ms\n";
  }
  if (overlay) overlay->finish();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (a.profile) {
    print_model_times(detector.model_times(), frames);
    print_pipeline_stats(ctx.device());
  }
  std::cout << "detected " << frames << " frame(s) into " << a.out << std::fixed << std::setprecision(2) << " ("
            << (frames ? timer.total("detect") / frames : 0) << " ms per frame of detection, " << seconds << " s in all)\n";
  return finish_status(source, frames);
}

}  // namespace

Command add_detect_command(CLI::App& app, const GlobalOptions& global) {
  CLI::App* sub = app.add_subcommand("detect", "built-in body, hand and face keypoint detection (MediaPipe models), "
                                               "written as OpenPose JSON with skeleton overlays");
  auto a = std::make_shared<DetectArgs>();
  sub->add_option("--input", a->input, "image, folder of images, video file, or webcam[:N]")->required();
  sub->add_option("--out", a->out, "output folder (default: out/detect)");
  sub->add_option("--models", a->detector.model_dir, "folder of the MediaPipe .tflite files")->default_val("data/mediapipe");
  sub->add_option("--pose-model", a->detector.pose_model, "pose_landmark_lite, pose_landmark_full or pose_landmark_heavy")
      ->check(CLI::IsMember({"pose_landmark_lite", "pose_landmark_full", "pose_landmark_heavy"}));
  add_detection_options(sub, a->detector);
  sub->add_option("--start-frame", a->start_frame, "first frame (videos, folders)");
  sub->add_option("--end-frame", a->end_frame, "last frame, inclusive");
  sub->add_option("--tile-size", a->detector.tile_fraction, "tile side for small people, fraction of the short side")
      ->check(CLI::Range(0.1, 1.0));
  sub->add_flag("--no-tiles", a->no_tiles, "only the whole-frame detector (misses small people, faster)");
  sub->add_flag("--no-overlay", a->no_overlay, "skip the skeleton overlays");
  sub->add_flag("--profile", a->profile, "print the detection time per frame");
  return {sub, [&global, a]() { return run_detect(global, *a); }};
}

}  // namespace vkm::cli
