// `vkmocap warmup`: builds every compute pipeline the default run uses
// (built-in detection: the six MediaPipe models) before any real frame, so
// both caches that make the next start fast are filled: the project's
// Vulkan pipeline cache (`vkmocap devices` says where) and the driver's own
// shader cache (lavapipe's compiled machine code). Setup runs it; run it
// again wherever the caches are moved to (a container image, a node's scratch).
//
// Rounds: Mesa 22.3's llvmpipe (lavapipe) keys a compiled compute variant on
// its whole variant key, and for a shader with several texel buffers part of
// that key is never written (make_variant_key zeroes only the first sampler
// entry; the sampler states of the others are stack bytes). What those bytes
// hold depends on what ran before on the driver's thread (the same in every
// process for the same work: with address randomisation off the cache grew
// file for file as with it on), and in particular on which earlier variants
// came from the cache and which were compiled. So a process whose earlier
// dispatches all hit the cache gives some later variants keys that the
// process which compiled them did not, and each process adds entries until
// the work's history stops changing.
//
// So a round is the work a real run does: every network once on blank
// crops (every pipeline, every batch size), then built-in detection on the
// frames of --input (sample photos and videos: setup passes OpenCV's), and
// rounds repeat in fresh processes (on llvmpipe only) until one adds nothing
// to the driver's cache, at most --rounds. Measured (bench/README.md, "Cold
// start", latest session): with blank crops alone the first `detect
// messi5.jpg` after warmup took 3.2 s against 1.3-1.4 s warm; after rounds
// that also detect on a photo and a video (what setup passes), 1.5-1.6 s.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <iomanip>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "compute/context.hpp"
#include "compute/gemm.hpp"
#include "host/cli/commands.hpp"
#include "host/cli/context_options.hpp"
#include "host/cli/detector_options.hpp"
#include "host/cli/driver_shader_cache.hpp"
#include "host/detect/holistic_detector.hpp"
#include "host/io/frame_source.hpp"
#include "host/io/usage_error.hpp"

extern char** environ;

namespace vkm::cli {
namespace {

struct WarmupArgs {
  host::detect::DetectorOptions detector;
  std::vector<std::string> inputs;  // detected on in every round
  int frames = 3;                   // of each video or folder
  int rounds = 8;
  bool detection_only = false;      // a later round with inputs: no blank crops
};

// Built-in detection on the first `frames` frames of each input, as
// `vkmocap detect` runs it (tiles, tracking across a video's frames, each
// input starting untracked as its own run would); the results are dropped:
// the point is the dispatches.
int detect_inputs(host::detect::HolisticDetector& detector, const WarmupArgs& a) {
  int frames = 0;
  for (const std::string& input : a.inputs) {
    host::io::FrameSource source(input);
    detector.reset_tracking();
    for (int f = 0; f < a.frames; ++f) {
      std::optional<host::io::Frame> frame = source.next();
      if (!frame) break;
      detector.detect(frame->image, source.is_video(), frame->seconds);
      ++frames;
    }
  }
  return frames;
}

// One more round in a fresh process (this executable, one round, output
// discarded); "" when it ran and succeeded, else what went wrong.
std::string run_round_in_new_process(const GlobalOptions& global, const WarmupArgs& a) {
  std::vector<std::string> args = {"/proc/self/exe"};
  if (global.device) args.insert(args.end(), {"--device", std::to_string(*global.device)});
  if (global.validation) args.push_back("--validation");
  args.insert(args.end(), {"warmup", "--models", a.detector.model_dir, "--pose-model", a.detector.pose_model,
                           "--face-model", a.detector.face_model, "--rounds", "1", "--frames", std::to_string(a.frames)});
  for (const std::string& input : a.inputs) args.insert(args.end(), {"--input", input});
  if (!a.inputs.empty()) args.push_back("--detection-only");
  std::vector<char*> argv;
  for (std::string& s : args) argv.push_back(s.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t files;
  if (posix_spawn_file_actions_init(&files) != 0) return "cannot prepare a process";
  int spawned = posix_spawn_file_actions_addopen(&files, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  if (spawned == 0) spawned = posix_spawn(&pid, "/proc/self/exe", &files, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&files);
  if (spawned != 0) return std::string("cannot start /proc/self/exe: ") + std::strerror(spawned);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return std::string("cannot wait for it: ") + std::strerror(errno);
  if (WIFSIGNALED(status)) return "killed by signal " + std::to_string(WTERMSIG(status));
  if (WIFEXITED(status) && WEXITSTATUS(status) != 0) return "exit code " + std::to_string(WEXITSTATUS(status));
  return "";
}

}  // namespace

Command add_warmup_command(CLI::App& app, const GlobalOptions& global) {
  CLI::App* sub = app.add_subcommand("warmup", "build every pipeline the default run uses, filling the caches");
  auto a = std::make_shared<WarmupArgs>();
  sub->add_option("--models", a->detector.model_dir, "folder of the MediaPipe .tflite files")->capture_default_str();
  sub->add_option("--pose-model", a->detector.pose_model, "pose landmark model: pose_landmark_lite|full|heavy")
      ->capture_default_str();
  add_face_model_option(sub, a->detector);
  sub->add_option("--input", a->inputs,
                  "image, folder or video file to run built-in detection on in every round, as a real run "
                  "does (repeatable; setup passes a photo and a video of OpenCV's samples)");
  sub->add_option("--frames", a->frames, "frames of each video or folder given as --input")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  sub->add_option("--rounds", a->rounds,
                  "at most this many rounds, each a fresh process, until one adds nothing to the driver's shader "
                  "cache (Mesa's; one round elsewhere)")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  // The rounds after the first, with inputs: the dispatches a real run makes
  // and nothing else (the first round built every pipeline already). Only
  // the first round passes it on, to single rounds that have inputs.
  sub->add_flag("--detection-only", a->detection_only)->group("");
  return {sub, [&global, a]() {
    const auto start = std::chrono::steady_clock::now();
    if (a->detection_only && (a->rounds != 1 || a->inputs.empty()))
      throw host::io::UsageError("--detection-only is for warmup's own later rounds (one round, with --input)");
    // An input that cannot be used fails now, not after the first round's
    // work: a webcam (its frames differ from round to round, so the rounds
    // would never settle), or one without a frame that decodes.
    for (const std::string& input : a->inputs) {
      if (host::io::FrameSource::names_webcam(input))
        throw host::io::UsageError(input + ": warmup takes images, folders and video files, not a webcam");
      host::io::FrameSource probe(input);
      if (!probe.next()) throw std::runtime_error(input + ": no frame of it could be decoded");
    }
    DriverShaderCache driver_cache;
    Device::PipelineStats stats;
    std::string device_name, pipeline_cache;
    int frames = 0;
    {
      Context ctx(context_options(global));
      Gemm gemm(ctx);
      host::detect::HolisticDetector detector(ctx, gemm, a->detector);
      if (!a->detection_only) detector.warm_up();
      frames = detect_inputs(detector, *a);
      ctx.device().save_pipeline_cache();
      stats = ctx.device().pipeline_stats();
      driver_cache = driver_shader_cache(ctx.device().info());
      device_name = ctx.device().info().name;
      pipeline_cache = ctx.device().pipeline_cache_file().string();
    }  // the driver writes its cache out when the device and instance go
    // Only llvmpipe has the stray key bytes; other drivers' caches are full
    // after one round.
    const bool repeat = driver_cache.mesa_folder && driver_cache.keys_vary_between_processes;
    int rounds = 1;
    CacheSize size = driver_cache.mesa_folder ? cache_size(*driver_cache.mesa_folder) : CacheSize{};
    while (repeat && rounds < a->rounds) {
      // The first round filled both caches: a later round that cannot run
      // (no /proc, a wrapper as /proc/self/exe) only leaves them less full.
      if (const std::string failed = run_round_in_new_process(global, *a); !failed.empty()) {
        std::cerr << "vkmocap: warmup: round " << rounds + 1 << " in a new process: " << failed
                  << "; the caches keep what the earlier rounds put there\n";
        break;
      }
      ++rounds;
      const CacheSize now = cache_size(*driver_cache.mesa_folder);
      const bool grew = now.bytes != size.bytes || now.files != size.files;
      size = now;
      if (!grew) break;
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    // On lavapipe the pipelines are compiled at their first dispatch, so the
    // time that counts is the whole run's, not vkCreateComputePipelines'.
    std::cout << std::fixed << std::setprecision(1) << "warmup: " << stats.created << " compute pipelines built and run once";
    if (!a->inputs.empty()) std::cout << ", detection on " << frames << " frame(s) of " << a->inputs.size() << " input(s)";
    std::cout << " in " << seconds << " s on " << device_name << "; pipeline cache " << pipeline_cache;
    if (driver_cache.mesa_folder)
      std::cout << "; driver shader cache " << driver_cache.mesa_folder->string() << ": " << size.files << " files after "
                << rounds << " round(s)";
    std::cout << "\n";
    return int(kOk);
  }};
}

}  // namespace vkm::cli
