// The per-track file (<stem>_tracks.npz) as `vkmocap export` reads it: the
// .npz, then every key's shape, order and value checks.
#include "host/animation/track_motion.hpp"
#include "models/formats/npz.hpp"
#include "tests/fuzz/fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    vkm::host::animation::read_tracks(vkm::fuzz::as_file(data, size, "_tracks.npz"));
  } catch (const vkm::formats::FormatError&) {
  }
  return 0;
}
