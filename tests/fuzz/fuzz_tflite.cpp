// TFLite flatbuffers from bytes (verified, then read; sparse constants densified).
#include "models/formats/tflite_model.hpp"
#include "models/formats/npz.hpp"
#include "tests/fuzz/fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    vkm::formats::tflite::parse_tflite(vkm::fuzz::bytes_of(data, size), "fuzz.tflite");
  } catch (const vkm::formats::FormatError&) {
  }
  return 0;
}
