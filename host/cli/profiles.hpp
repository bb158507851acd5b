#pragma once
// What --profile prints beside the per-stage times: the pipelines a process
// built, and where built-in detection spent its time per model.
#include <iomanip>
#include <iostream>
#include <vector>

#include "compute/device.hpp"
#include "host/detect/holistic_detector.hpp"

namespace vkm::cli {

// What starting cost this process (under --profile): pipelines compiled and
// the time it took, and where the caches that save it next time live.
inline void print_pipeline_stats(const Device& device) {
  const Device::PipelineStats stats = device.pipeline_stats();
  std::cerr << std::fixed << std::setprecision(1) << "pipelines: " << stats.created << " created, "
            << stats.milliseconds << " ms in vkCreateComputePipelines"
            << (device.is_cpu() ? " (lavapipe compiles each at its first dispatch: the first frame's time)" : "")
            << "; cache " << device.pipeline_cache_file().string() << "\n";
}

// Per model: calls per frame and time per frame, over `frames` frames.
inline void print_model_times(const std::vector<host::detect::ModelTime>& times, int frames) {
  if (frames <= 0) return;
  std::cerr << std::fixed << std::setprecision(1) << "detection per frame, by model:";
  for (const host::detect::ModelTime& t : times)
    std::cerr << " " << t.model << " " << double(t.calls) / frames << " calls (" << double(t.crops) / frames << " crops) "
              << t.milliseconds / frames << " ms;";
  std::cerr << "\n";
}

}  // namespace vkm::cli
