#pragma once
// The built-in detector's command-line options that several subcommands
// share: the face mesh model (`detect`, `run`, `warmup`), and the batch size
// and landmark smoothing of a detection run (`detect`, `run`).
#include <CLI/CLI.hpp>

#include <cstdint>

#include "host/detect/holistic_detector.hpp"

namespace vkm::cli {

inline void add_face_model_option(CLI::App* sub, host::detect::DetectorOptions& d) {
  sub->add_option("--face-model", d.face_model,
                  "face_landmark_with_attention (the mesh and irises: eye poses) or face_landmark (the mesh, ~20 ms a face less)")
      ->check(CLI::IsMember({"face_landmark_with_attention", "face_landmark"}))
      ->capture_default_str();
}

inline void add_detection_options(CLI::App* sub, host::detect::DetectorOptions& d) {
  sub->add_option("--max-batch", d.max_batch,
                  "crops per detector network call at most (1: one by one; batches are faster in videos and take "
                  "memory: about 1 GB resident for a video's detection against 0.4 GB)")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  sub->add_flag("--raw-landmarks", [&d](std::int64_t) { d.smooth_landmarks = false; },
                "video: each frame's landmarks (pose, world, hands, face) as the models give them (default: "
                "smoothed over time as MediaPipe's video graphs do)");
  add_face_model_option(sub, d);
}

}  // namespace vkm::cli
