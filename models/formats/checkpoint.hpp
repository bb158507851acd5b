#pragma once
// PyTorch checkpoints without Python: .pth/.pt files in the zip format
// (data.pkl + data/N records) and the legacy pre-1.6 format (five pickles,
// then raw storages), read through the safe pickle reader. The state dict is
// found at the top level or under `state_dict`, `model`, ...; `module.`
// prefixes (DataParallel) are stripped. Also numpy arrays inside plain
// pickles (FrankMocap's mean_mano_params.pkl).
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "models/formats/npz.hpp"
#include "models/formats/pickle.hpp"

namespace vkm::formats {

struct TensorData {
  std::string dtype;  // "float32", "float64", "float16", "int64", ...
  std::vector<int64_t> shape;
  std::vector<float> values;  // C order, converted to float

  int64_t numel() const;
};

using StateDict = std::map<std::string, TensorData>;

StateDict load_checkpoint(const std::string& path);

// A plain pickle file (no torch storages): its parsed object.
PickleRef load_pickle_file(const std::string& path);

// A numpy array recorded by numpy.core.multiarray._reconstruct + BUILD.
NpyArray numpy_array(const PickleRef& value, const std::string& where);

// The value of `key` in a pickled dict (or OrderedDict), or null.
PickleRef dict_get(const PickleRef& dict, const std::string& key);

}  // namespace vkm::formats
