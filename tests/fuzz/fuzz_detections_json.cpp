// FrankMocap bbox JSON and OpenPose JSON from a file (both readers on each input).
#include <stdexcept>

#include "host/io/detections_json.hpp"
#include "tests/fuzz/fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string& path = vkm::fuzz::as_file(data, size, ".json");
  try {
    vkm::host::io::read_bbox_json(path);
  } catch (const std::runtime_error&) {
  }
  try {
    vkm::host::io::read_openpose_json(path);
  } catch (const std::runtime_error&) {
  }
  return 0;
}
