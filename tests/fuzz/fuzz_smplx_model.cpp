// SMPL-X model files (.npz) and parameter case files from a file.
#include "models/formats/npz.hpp"
#include "smplx/model.hpp"
#include "smplx/params_file.hpp"
#include "tests/fuzz/fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string& path = vkm::fuzz::as_file(data, size, ".npz");
  try {
    vkm::smplx::load_model(path);
  } catch (const vkm::formats::FormatError&) {
  }
  try {
    vkm::smplx::read_case_file(path);
  } catch (const vkm::formats::FormatError&) {
  }
  return 0;
}
