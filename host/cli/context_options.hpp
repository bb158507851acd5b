#pragma once
#include <iomanip>
#include <iostream>

#include "compute/context.hpp"
#include "compute/device.hpp"
#include "host/cli/commands.hpp"

namespace vkm::cli {

// The runtime options that every subcommand shares.
inline ContextOptions context_options(const GlobalOptions& global) {
  ContextOptions options;
  options.device = global.device;
  if (global.validation) options.instance.validation = true;
  return options;
}

// What starting cost this process (under --profile): pipelines compiled and
// the time it took, and where the caches that save it next time live.
inline void print_pipeline_stats(const Device& device) {
  const Device::PipelineStats stats = device.pipeline_stats();
  std::cerr << std::fixed << std::setprecision(1) << "pipelines: " << stats.created << " created, "
            << stats.milliseconds << " ms in vkCreateComputePipelines"
            << (device.is_cpu() ? " (lavapipe compiles each at its first dispatch: the first frame's time)" : "")
            << "; cache " << device.pipeline_cache_file().string() << "\n";
}

}  // namespace vkm::cli
