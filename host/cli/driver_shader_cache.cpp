#include "host/cli/driver_shader_cache.hpp"

#include <cstdlib>
#include <system_error>

namespace vkm::cli {

DriverShaderCache driver_shader_cache(const DeviceInfo& d) {
  auto env = [](const char* name) -> std::string {
    const char* v = std::getenv(name);
    return v && *v ? v : "";
  };
  const std::string home = env("HOME"), xdg = env("XDG_CACHE_HOME");
  const std::string cache = !xdg.empty() ? xdg : home.empty() ? "" : home + "/.cache";
  if (d.driver_name.find("NVIDIA") != std::string::npos) {
    if (const std::string dir = env("__GL_SHADER_DISK_CACHE_PATH"); !dir.empty()) return {dir, std::nullopt};
    return {cache.empty() ? "" : cache + "/nvidia/GLCache (__GL_SHADER_DISK_CACHE_PATH moves it)", std::nullopt};
  }
  const bool llvmpipe = d.driver_name.find("llvmpipe") != std::string::npos;
  const bool mesa = llvmpipe || d.driver_name.find("radv") != std::string::npos ||
                    d.driver_name.find("Intel") != std::string::npos || d.driver_info.find("Mesa") != std::string::npos;
  if (!mesa) return {};
  if (env("MESA_SHADER_CACHE_DISABLE") == "true" || env("MESA_SHADER_CACHE_DISABLE") == "1")
    return {"disabled (MESA_SHADER_CACHE_DISABLE)", std::nullopt};
  if (const std::string dir = env("MESA_SHADER_CACHE_DIR"); !dir.empty()) return {dir, std::filesystem::path(dir), llvmpipe};
  if (cache.empty()) return {};
  return {cache + "/mesa_shader_cache (MESA_SHADER_CACHE_DIR moves it)",
          std::filesystem::path(cache) / "mesa_shader_cache", llvmpipe};
}

CacheSize cache_size(const std::filesystem::path& folder) {
  std::error_code ec;
  CacheSize size;
  for (auto it = std::filesystem::recursive_directory_iterator(folder, ec);
       !ec && it != std::filesystem::recursive_directory_iterator(); it.increment(ec))
    if (it->is_regular_file(ec)) {
      ++size.files;
      const std::uintmax_t bytes = it->file_size(ec);
      if (!ec) size.bytes += bytes;
      ec.clear();
    }
  return size;
}

}  // namespace vkm::cli
