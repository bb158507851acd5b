#pragma once
#include "compute/context.hpp"
#include "host/cli/commands.hpp"

namespace vkm::cli {

// The runtime options that every subcommand shares.
inline ContextOptions context_options(const GlobalOptions& global) {
  ContextOptions options;
  options.device = global.device;
  if (global.validation) options.instance.validation = true;
  return options;
}

}  // namespace vkm::cli
