#include "host/io/atomic_file.hpp"

#include <filesystem>
#include <stdexcept>
#include <system_error>

namespace vkm::host::io {

std::string partial_path(const std::string& path) {
  const std::filesystem::path p(path);
  return (p.parent_path() / (p.stem().string() + ".partial" + p.extension().string())).string();
}

void commit(const std::string& path) {
  std::error_code ec;
  std::filesystem::rename(partial_path(path), path, ec);
  if (ec) throw std::runtime_error(path + ": cannot finish writing (" + ec.message() + ")");
}

}  // namespace vkm::host::io
