#pragma once
// Helpers for the libFuzzer harnesses: the input as a string, and as a file
// for readers that take a path (libzip, the JSON readers), in /dev/shm when
// it exists. A harness passes when the reader returns or throws one of the
// project's errors: anything else (a crash, a sanitizer report, a foreign
// exception escaping) fails it.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace vkm::fuzz {

inline std::string bytes_of(const uint8_t* data, size_t size) { return std::string(reinterpret_cast<const char*>(data), size); }

inline const std::string& scratch_path(const char* suffix) {
  static const std::string path = (std::filesystem::exists("/dev/shm") ? std::string("/dev/shm") : std::string("/tmp")) +
                                  "/vkmocap_fuzz_" + std::to_string(getpid()) + suffix;
  return path;
}

inline const std::string& as_file(const uint8_t* data, size_t size, const char* suffix) {
  const std::string& path = scratch_path(suffix);
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data), std::streamsize(size));
  return path;
}

}  // namespace vkm::fuzz
