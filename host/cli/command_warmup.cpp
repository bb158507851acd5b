// `vkmocap warmup`: builds every compute pipeline the default run uses
// (built-in detection: the six MediaPipe models) before any real frame, so
// both caches that make the next start fast are filled: the project's
// Vulkan pipeline cache (`vkmocap devices` says where) and the driver's own
// shader cache (lavapipe's compiled machine code). Setup runs it; run it
// again wherever the caches are moved to (a container image, a node's scratch).
#include <chrono>
#include <iomanip>
#include <iostream>

#include "compute/context.hpp"
#include "compute/gemm.hpp"
#include "host/cli/commands.hpp"
#include "host/cli/context_options.hpp"
#include "host/cli/detector_options.hpp"
#include "host/detect/holistic_detector.hpp"

namespace vkm::cli {

Command add_warmup_command(CLI::App& app, const GlobalOptions& global) {
  CLI::App* sub = app.add_subcommand("warmup", "build every pipeline the default run uses, filling the caches");
  auto options = std::make_shared<host::detect::DetectorOptions>();
  sub->add_option("--models", options->model_dir, "folder of the MediaPipe .tflite files")->capture_default_str();
  sub->add_option("--pose-model", options->pose_model, "pose landmark model: pose_landmark_lite|full|heavy")
      ->capture_default_str();
  add_face_model_option(sub, *options);
  return {sub, [&global, options]() {
    const auto start = std::chrono::steady_clock::now();
    Context ctx(context_options(global));
    Gemm gemm(ctx);
    host::detect::HolisticDetector detector(ctx, gemm, *options);
    detector.warm_up();
    ctx.device().save_pipeline_cache();
    const Device::PipelineStats stats = ctx.device().pipeline_stats();
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    // On lavapipe the pipelines are compiled at their first dispatch, so the
    // time that counts is the whole run's, not vkCreateComputePipelines'.
    std::cout << std::fixed << std::setprecision(1) << "warmup: " << stats.created << " compute pipelines built and run once in "
              << seconds << " s on " << ctx.device().info().name << "; pipeline cache "
              << ctx.device().pipeline_cache_file().string() << "\n";
    return int(kOk);
  }};
}

}  // namespace vkm::cli
