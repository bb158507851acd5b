// Pickles from bytes, with the checkpoint reader's allowed globals.
#include "models/formats/npz.hpp"
#include "models/formats/pickle.hpp"
#include "tests/fuzz/fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    std::size_t offset = 0;
    vkm::formats::parse_pickle(vkm::fuzz::bytes_of(data, size), offset, "fuzz.pkl");
  } catch (const vkm::formats::FormatError&) {
  }
  return 0;
}
