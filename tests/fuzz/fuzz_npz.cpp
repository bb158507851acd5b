// .npz archives from a file (libzip, then every member through parse_npy).
#include "models/formats/npz.hpp"
#include "tests/fuzz/fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    vkm::formats::read_npz(vkm::fuzz::as_file(data, size, ".npz"));
  } catch (const vkm::formats::FormatError&) {
  }
  return 0;
}
