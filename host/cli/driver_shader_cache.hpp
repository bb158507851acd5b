#pragma once
// Where the driver keeps compiled shaders between processes, for the drivers
// whose rule is known: Mesa's (lavapipe, RADV, ANV) and NVIDIA's.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "compute/device.hpp"

namespace vkm::cli {

struct DriverShaderCache {
  std::string description;                        // for `vkmocap devices`; empty: unknown
  std::optional<std::filesystem::path> mesa_folder;  // Mesa's folder, when Mesa caches on disk
  // llvmpipe (Mesa 22.3) keys some compute variants on bytes it never
  // writes, so a fresh process misses some of what the last one cached
  // (host/cli/command_warmup.cpp repeats for it).
  bool keys_vary_between_processes = false;
};

DriverShaderCache driver_shader_cache(const DeviceInfo& device);

// The files under `folder` and their bytes (0 when it does not exist): how
// `vkmocap warmup` sees the driver's cache grow (bytes, for Mesa's
// single-file cache; files, for a cache that evicts as it adds).
struct CacheSize {
  std::size_t files = 0;
  std::uintmax_t bytes = 0;
};
CacheSize cache_size(const std::filesystem::path& folder);

}  // namespace vkm::cli
