// MediaPipe's canonical face mesh from bytes (models/formats/face_geometry.hpp).
#include "models/formats/face_geometry.hpp"
#include "models/formats/npz.hpp"
#include "tests/fuzz/fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    vkm::formats::parse_canonical_face_mesh(vkm::fuzz::bytes_of(data, size), "fuzz.binarypb");
  } catch (const vkm::formats::FormatError&) {
  }
  return 0;
}
