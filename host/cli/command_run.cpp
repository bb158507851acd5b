// `vkmocap run`: the whole-body pipeline (FM-CP) over an image, a folder, a
// video or a webcam, with boxes or OpenPose keypoints from JSON, writing
// per-frame JSON/NPZ, overlays (PNG per frame, MP4 per video) and meshes.

#include <chrono>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <fstream>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

#include "compute/context.hpp"
#include "compute/error.hpp"
#include "host/animation/exporter.hpp"
#include "host/cli/commands.hpp"
#include "host/cli/context_options.hpp"
#include "host/cli/detector_options.hpp"
#include "host/cli/profiles.hpp"
#include "host/cli/interrupt.hpp"
#include "host/detect/holistic_detector.hpp"
#include "host/detect/openpose_keypoints.hpp"
#include "host/io/atomic_file.hpp"
#include "host/io/detections_json.hpp"
#include "host/io/frame_source.hpp"
#include "host/io/keypoints_writer.hpp"
#include "host/io/mesh_writer.hpp"
#include "host/io/overlay_writer.hpp"
#include "host/io/params_writers.hpp"
#include "host/io/tracks_writer.hpp"
#include "host/pipeline.hpp"
#include "host/smooth/offline_smoother.hpp"
#include "models/formats/face_geometry.hpp"
#include "host/render/mesh_renderer.hpp"
#include "host/render/overlay.hpp"

namespace vkm::cli {
namespace {

namespace fs = std::filesystem;

struct RunArgs {
  std::string input, out = "out", boxes, keypoints, integration = "copy-paste", export_formats, summary;
  host::detect::DetectorOptions detector;
  host::PipelineFiles files;
  int start_frame = 0, end_frame = -1;
  bool save_mesh = false, profile = false, no_overlay = false, independent_frames = false;
  bool smooth_given = false;  // else: offline for files, light for a webcam (no frames to wait for)
  host::PipelineOptions options;
};

// The JSON for a frame: FILE itself, or DIR/<name>.json (also <name>_bbox.json, <name>_keypoints.json).
std::optional<std::string> json_for(const std::string& where, const std::string& name, const char* suffix) {
  if (where.empty()) return std::nullopt;
  if (fs::is_regular_file(where)) return where;
  for (std::string candidate : {name + ".json", name + suffix})
    if (fs::is_regular_file(fs::path(where) / candidate)) return (fs::path(where) / candidate).string();
  return std::nullopt;
}

void progress(int done, int total, double seconds) {
  const double fps = seconds > 0 ? done / seconds : 0;
  if (total > 0) {
    const int width = 30, filled = std::min(width, done * width / std::max(total, 1));
    std::cerr << "\r[" << std::string(filled, '#') << std::string(width - filled, ' ') << "] " << done << "/" << total;
  } else {
    std::cerr << "\r" << done << " frames";
  }
  std::cerr << ", " << std::fixed << std::setprecision(2) << fps << " frames/s" << std::flush;
}

}  // namespace

// Exit 0 only when every requested frame was processed (shared with `detect`).
int finish_status(const host::io::FrameSource& source, int frames) {
  if (InterruptGuard::received()) {
    std::cerr << "vkmocap: interrupted (signal " << InterruptGuard::received() << ") after " << frames
              << " frame(s); every file written is complete\n";
    return InterruptGuard::exit_code();
  }
  if (frames == 0) {
    std::cerr << "vkmocap: error: " << source.input() << ": no frame could be decoded\n";
    return kRuntimeError;
  }
  int status = kOk;
  if (source.skipped()) {
    std::cerr << "vkmocap: error: " << source.skipped() << " frame(s) of " << source.input()
              << " could not be decoded and were skipped\n";
    status = kRuntimeError;
  }
  if (const std::string early = source.ended_early(frames); !early.empty()) {
    std::cerr << "vkmocap: error: " << early << "; " << frames << " frame(s) written\n";
    status = kRuntimeError;
  }
  return status;
}

namespace {

int run(const GlobalOptions& global, const RunArgs& a) {
  host::io::FrameSource source(a.input, a.start_frame, a.end_frame);  // unreadable input: clear error first
  host::io::make_output_folder(a.out);
  const bool sequence = (source.is_video() || source.frame_count() > 1) && !a.independent_frames;
  if (!a.export_formats.empty()) {
    try {
      host::animation::parse_formats(a.export_formats);
    } catch (const std::invalid_argument& e) {
      throw host::io::UsageError(std::string("--export: ") + e.what());
    }
    if (!sequence)
      throw host::io::UsageError("--export needs a video or a folder of frames with tracking (not a single image, "
                                 "not --independent-frames)");
  }
  Context ctx(context_options(global));
  host::PipelineOptions options = a.options;
  options.integration = a.integration;
  if (!a.smooth_given) {
    // The One-Euro settings given alone ask for the causal filter.
    const bool tuned = a.options.smooth_cutoff > 0 || a.options.smooth_beta >= 0;
    options.smooth = source.frame_count() < 0 || tuned ? host::smooth::SmoothLevel::light : host::smooth::SmoothLevel::offline;
  }
  if (host::integrate::integration_mode(a.integration).needs_regression &&
      (a.files.body_checkpoint.empty() || a.files.hand_checkpoint.empty())) {
    std::cerr << "vkmocap: error: --integration " << a.integration << " needs the body and hand modules: give "
              << "--body-checkpoint, --hand-checkpoint and --hand-mean (README: bringing FrankMocap's checkpoints)\n";
    if (!fs::is_regular_file(a.files.smplx_model))
      std::cerr << "vkmocap: error: " << a.files.smplx_model << ": no such file; it is the SMPL-X body model (--smplx: "
                << "the official SMPLX_NEUTRAL.npz, or data/smplx_default.npz made by setup)\n";
    return kUsageError;
  }
  // The face stage fits the 468 face-mesh points of built-in detection (or
  // of `vkmocap detect`'s keypoint JSON) through MediaPipe's canonical mesh.
  host::PipelineFiles files = a.files;
  const fs::path mesh = fs::path(a.detector.model_dir) / formats::kCanonicalFaceMeshFile;
  if (a.boxes.empty() && options.face && fs::is_regular_file(mesh))
    files.face_mesh = mesh.string();
  else if (a.boxes.empty() && a.keypoints.empty() && options.face)
    std::cerr << "vkmocap: note: " << mesh.string() << ": no such file (scripts/fetch_mediapipe.sh fetches it); "
              << "the face stage fits the 70 OpenPose face points\n";
  host::Pipeline pipeline(ctx, files, options);
  // Without boxes or keypoints from JSON: built-in detection (MediaPipe's models).
  std::unique_ptr<Gemm> gemm;
  std::unique_ptr<host::detect::HolisticDetector> detector;
  if (a.boxes.empty() && a.keypoints.empty()) {
    gemm = std::make_unique<Gemm>(ctx);
    detector = std::make_unique<host::detect::HolisticDetector>(ctx, *gemm, a.detector);
  }
  host::StageTimer timer;
  // The outputs, in the order they are written for each frame.
  std::vector<std::unique_ptr<host::io::FrameWriter>> writers;
  if (detector) writers.push_back(std::make_unique<host::io::KeypointsWriter>(a.out));
  writers.push_back(std::make_unique<host::io::ParamsJsonWriter>(a.out));
  writers.push_back(std::make_unique<host::io::ParamsNpzWriter>(a.out));
  if (a.save_mesh) writers.push_back(std::make_unique<host::io::MeshWriter>(a.out, pipeline.model().faces));
  std::unique_ptr<host::io::OverlayWriter> overlay;
  std::unique_ptr<host::render::MeshRenderer> renderer;  // off-screen Vulkan rendering, one per frame size
  if (!a.no_overlay)
    overlay = std::make_unique<host::io::OverlayWriter>(a.out, source, [&](const host::FrameResult& f) {
      if (!renderer || renderer->width() != f.image.cols || renderer->height() != f.image.rows)
        renderer = std::make_unique<host::render::MeshRenderer>(ctx, f.image.cols, f.image.rows);
      return host::render::render_overlay(f.image, f.people, pipeline.model().faces, *renderer);
    });
  const auto start = std::chrono::steady_clock::now();
  int frames = 0, most_in_a_frame = 0;
  std::set<int> tracks;  // the people of a sequence, by person_id
  const bool show_progress = source.is_video() || source.frame_count() > 1;
  const double fps = source.is_video() && source.fps() > 0 ? source.fps() : 30.0;
  if (sequence)
    writers.push_back(std::make_unique<host::io::TracksWriter>(
        a.out, source.stem(), fps, [&pipeline](const std::vector<host::BodyParams>& p) { return pipeline.openpose_joints(p); }));
  // --smooth offline: the tracked detections, then the fitted parameters,
  // through zero-phase windows that wait for later frames.
  std::unique_ptr<host::smooth::OfflineSmoother> offline;
  if (sequence && options.smooth == host::smooth::SmoothLevel::offline)
    offline = std::make_unique<host::smooth::OfflineSmoother>(
        fps, [&](const host::FrameResult& f, const std::vector<host::PersonDetection>& people) {
          return pipeline.estimate_tracked(f.image, people, timer, host::SequenceTime{f.index / fps});
        });
  // A finished frame: posed (unless process() did), rendered, written.
  auto emit = [&](host::FrameResult& result, bool posed) {
    if (!posed) pipeline.pose(result.people, result.image.size(), timer);
    if (overlay) {
      host::ScopedStage s(timer, "render");
      overlay->write(result);
    }
    {
      host::ScopedStage s(timer, "write");
      for (const auto& w : writers) w->write(result);
    }
    ++frames;
    most_in_a_frame = std::max(most_in_a_frame, int(result.people.size()));
    for (const host::PersonResult& r : result.people)
      if (r.detection.track_id >= 0) tracks.insert(r.detection.track_id);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (show_progress) progress(frames, source.frame_count(), seconds);
    if (a.profile) {
      std::cerr << (show_progress ? "\n" : "") << std::fixed << std::setprecision(1) << "frame " << result.name << " ("
                << result.people.size() << " people):";
      for (const std::string& stage : timer.stages()) std::cerr << " " << stage << " " << timer.last(stage) << " ms";
      for (const host::PersonResult& r : result.people)
        if (r.fit_error_px >= 0) std::cerr << "; fit: mean keypoint error " << r.fit_error_px << " px";
      std::cerr << "\n";
    }
  };
  InterruptGuard interrupt;
  while (!InterruptGuard::received()) {
    std::optional<host::io::Frame> frame;
    {
      host::ScopedStage s(timer, "decode");
      frame = source.next();
    }
    if (!frame) break;
    host::FrameResult result;
    result.index = frame->index;
    result.name = frame->name;
    result.image = frame->image;
    if (detector) {
      host::ScopedStage s(timer, "detect");
      result.detections = host::detect::person_detections(detector->detect(frame->image, source.is_video() && !a.independent_frames, frame->seconds));
    } else if (auto j = json_for(a.keypoints, frame->name, "_keypoints.json")) {
      result.detections = host::io::read_openpose_json(*j);
    } else if (auto b = json_for(a.boxes, frame->name, "_bbox.json")) {
      result.detections = host::io::read_bbox_json(*b);
    }
    // A video, webcam or folder of frames is a sequence: people are tracked
    // and their motion smoothed (folders at 30 frames/s).
    std::optional<host::SequenceTime> time;
    if (sequence) time = host::SequenceTime{frame->index / fps};
    if (offline) {  // the frame comes out two half windows later
      std::vector<host::PersonDetection> people = result.detections;
      pipeline.track(people, timer);
      for (host::FrameResult& ready : offline->push(std::move(result), std::move(people))) emit(ready, false);
    } else {
      result.people = pipeline.process(frame->image, result.detections, timer, time);
      emit(result, true);
    }
  }
  if (offline)
    for (host::FrameResult& ready : offline->finish()) emit(ready, false);
  if (overlay) overlay->finish();
  for (const auto& w : writers) w->finish();
  if (show_progress) std::cerr << "\n";
  if (a.profile && frames > 0) {
    std::cerr << std::fixed << std::setprecision(1) << "mean over " << frames << " frame(s):";
    for (const std::string& stage : timer.stages()) std::cerr << " " << stage << " " << timer.total(stage) / frames << " ms";
    std::cerr << "\n";
    if (detector) print_model_times(detector->model_times(), frames);
    print_pipeline_stats(ctx.device());
  }
  std::cout << "processed " << frames << " frame(s) into " << a.out << "\n";
  int status = finish_status(source, frames);
  if (!a.export_formats.empty() && frames > 0 && !InterruptGuard::received()) {
    const fs::path tracks_file = fs::path(a.out) / (source.stem() + "_tracks.npz");
    if (!fs::is_regular_file(tracks_file)) {
      std::cerr << "vkmocap: error: --export: no one was tracked in " << a.input << ", nothing to export\n";
      if (status == kOk) status = kRuntimeError;
    } else {
      const int exported = export_animation(tracks_file.string(), a.files.smplx_model, a.export_formats, a.out);
      if (status == kOk) status = exported;
    }
  }
  if (!a.summary.empty()) {
    // People: the tracks of a sequence, else the most seen in one frame.
    const int people = tracks.empty() ? most_in_a_frame : int(tracks.size());
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const nlohmann::json summary = {{"input", a.input},   {"out", a.out},         {"frames", frames},
                                    {"people", people},   {"seconds", seconds},   {"exit_status", status}};
    std::ofstream(host::io::partial_path(a.summary)) << summary.dump(1, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
    host::io::commit(a.summary);
  }
  return status;
}

}  // namespace

Command add_run_command(CLI::App& app, const GlobalOptions& global) {
  CLI::App* sub = app.add_subcommand("run", "whole-body capture (FM-CP) of images, a folder, a video or a webcam");
  auto a = std::make_shared<RunArgs>();
  sub->add_option("--input", a->input, "image, folder of images, video file, or webcam[:N]")->required();
  sub->add_option("--out", a->out, "output folder (default: out)");
  sub->add_option("--boxes", a->boxes, "FrankMocap bbox JSON: a file, or a folder with <frame>.json "
                                      "(without --boxes and --keypoints: built-in detection)");
  sub->add_option("--keypoints", a->keypoints, "OpenPose JSON: a file, or a folder with <frame>_keypoints.json");
  sub->add_option("--smplx", a->files.smplx_model, "SMPL-X model .npz")->default_val("data/smplx_default.npz");
  sub->add_option("--body-checkpoint", a->files.body_checkpoint, "FrankMocap body module checkpoint");
  sub->add_option("--hand-checkpoint", a->files.hand_checkpoint, "FrankMocap hand module checkpoint");
  sub->add_option("--hand-mean", a->files.hand_mean, "FrankMocap's mean_mano_params.pkl");
  sub->add_option("--start-frame", a->start_frame, "first frame (videos, folders)");
  sub->add_option("--end-frame", a->end_frame, "last frame, inclusive");
  std::string modes;
  std::vector<std::string> names;
  for (const host::integrate::IntegrationMode& m : host::integrate::integration_modes())
    modes += "\n  " + m.name + ": " + m.description, names.push_back(m.name);
  sub->add_option("--integration", a->integration, "how body and hands become one SMPL-X body:" + modes)
      ->check(CLI::IsMember(names));
  sub->add_option("--models", a->detector.model_dir, "folder of the MediaPipe .tflite files (built-in detection)")
      ->default_val("data/mediapipe");
  add_detection_options(sub, a->detector);
  sub->add_option("--wrist-weights", a->options.integration_options.wrist_weights,
                  "wrist network weights (--integration wrist; `vkmocap wrist train` makes them)")
      ->default_val("data/wrist_default.npz");
  sub->add_option("--wrist-target", a->options.integration_options.wrist_target,
                  "where --integration wrist moves each wrist: auto (the detected wrist, else the hand module's), "
                  "keypoints (detected only) or hand-module (the hand module's crop camera, as the paper)")
      ->transform(CLI::CheckedTransformer(
          std::map<std::string, host::integrate::WristTarget>{{"auto", host::integrate::WristTarget::automatic},
                                                             {"keypoints", host::integrate::WristTarget::keypoints},
                                                             {"hand-module", host::integrate::WristTarget::hand_module}},
          CLI::ignore_case))
      ->default_str("auto");
  sub->add_option("--smooth", a->options.smooth,
                  "videos and folders of frames: per-person motion smoothing (One-Euro filter on the parameters, "
                  "one shape per track): none, light, strong, or offline (zero-phase: Whittaker smoothing of the "
                  "detected keypoints, then of the fitted parameters, each over +-0.4 s of frames, at least 4; "
                  "output lags by twice that many frames)")
      ->transform(CLI::CheckedTransformer(std::map<std::string, host::smooth::SmoothLevel>{
                                              {"none", host::smooth::SmoothLevel::none},
                                              {"light", host::smooth::SmoothLevel::light},
                                              {"strong", host::smooth::SmoothLevel::strong},
                                              {"offline", host::smooth::SmoothLevel::offline}},
                                          CLI::ignore_case))
      ->default_str("offline for files, light for a webcam")
      ->each([a](const std::string&) { a->smooth_given = true; });
  sub->add_flag("--offline", [a](std::int64_t) { a->options.smooth = host::smooth::SmoothLevel::offline, a->smooth_given = true; },
                "the same as --smooth offline (smoothing that uses later frames too)");
  sub->add_option("--focal", a->options.focal_px,
                  "the camera's focal length in pixels, for `transl` (default: a 60-degree horizontal field of view)")
      ->check(CLI::PositiveNumber);
  sub->add_flag("--independent-frames", a->independent_frames,
                "each frame on its own: no tracking (person_id -1, and the detector does not follow crops), no warm starts, no smoothing (unrelated photos)");
  sub->add_option("--smooth-cutoff", a->options.smooth_cutoff,
                  "the One-Euro filter's cut-off when still, Hz (lower: smoother, more lag; default: the level's)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--smooth-beta", a->options.smooth_beta,
                  "how fast the cut-off rises with speed (higher: less lag in fast motion; default: the level's)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--export", a->export_formats,
                  "videos and folders: also write each tracked person's animation (glb, bvh and/or fbx, "
                  "comma-separated; fbx through Blender): <stem>_person<ID>.<format>, as `vkmocap export` does");
  sub->add_option("--summary", a->summary,
                  "also write a JSON summary of the run to this file: frames, people (tracks, or the most in one "
                  "frame), seconds, exit status (what `vkmocap batch` records)");
  sub->add_flag("--save-mesh", a->save_mesh, "also write each person's mesh (OBJ and PLY)");
  sub->add_flag("--fast", a->options.fast, "hand boxes from the body estimate's hand joints where none are given");
  sub->add_flag("--profile", a->profile, "print per-stage times per frame and their means");
  sub->add_flag("--no-overlay", a->no_overlay, "skip the rendered overlays");
  sub->add_flag("--no-face", [a](std::int64_t) { a->options.face = false; },
                "skip the face stage (jaw, expression and head from the face points)");
  return {sub, [&global, a]() { return run(global, *a); }};
}

}  // namespace vkm::cli
