#include "host/io/usage_error.hpp"

#include <filesystem>
#include <system_error>

namespace vkm::host::io {

void make_output_folder(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(path, ec) && !fs::is_directory(path, ec))
    throw UsageError("--out " + path + ": is a file, not a folder");
  fs::create_directories(path, ec);
  if (ec) throw UsageError("--out " + path + ": cannot create the folder (" + ec.message() + ")");
}

}  // namespace vkm::host::io
