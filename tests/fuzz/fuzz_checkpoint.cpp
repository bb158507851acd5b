// PyTorch checkpoints from a file: zip serialisation or legacy pickles.
#include "models/formats/checkpoint.hpp"
#include "models/formats/npz.hpp"
#include "tests/fuzz/fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    vkm::formats::load_checkpoint(vkm::fuzz::as_file(data, size, ".pth"));
  } catch (const vkm::formats::FormatError&) {
  }
  return 0;
}
