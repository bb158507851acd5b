// .npy arrays from bytes (models/formats/npz.hpp: parse_npy).
#include "models/formats/npz.hpp"
#include "tests/fuzz/fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    vkm::formats::parse_npy(vkm::fuzz::bytes_of(data, size), "fuzz.npy");
  } catch (const vkm::formats::FormatError&) {
  }
  return 0;
}
