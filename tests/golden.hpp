#pragma once
// Where the reference outputs live: ../shared/golden beside the checkout
// (VKMOCAP_GOLDEN overrides).
#include <cstdlib>
#include <filesystem>
#include <string>

namespace vkm::test {

inline std::filesystem::path golden_dir() {
  if (const char* dir = std::getenv("VKMOCAP_GOLDEN")) return dir;
  return std::filesystem::path(VKMOCAP_SOURCE_DIR) / ".." / "shared" / "golden";
}

}  // namespace vkm::test
