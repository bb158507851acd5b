#include "models/formats/mediapipe_operators.hpp"

#include <flatbuffers/flexbuffers.h>

#include <cmath>
#include <vector>

#include "models/formats/npz.hpp"

namespace vkm::formats::tflite {
namespace {

[[noreturn]] void fail(const std::string& where, const std::string& what) { throw FormatError(where + ": " + what); }

// Views the options map; every read names the field when it is absent or wrong.
class FlexOptions {
 public:
  FlexOptions(const uint8_t* bytes, std::size_t size, const std::string& where) : where_(where) {
    if (!bytes || size == 0) fail(where, "has no options");
    // TFLite does not align custom options inside the flatbuffer, so the
    // verifier checks bounds and types but not alignment.
    flexbuffers::Verifier verifier(bytes, size, nullptr, /*check_alignment=*/false);
    if (!verifier.VerifyBuffer()) fail(where, "corrupt options (not a valid FlexBuffer)");
    const flexbuffers::Reference root = flexbuffers::GetRoot(bytes, size);
    if (!root.IsMap()) fail(where, "options are not a FlexBuffer map");
    map_ = root.AsMap();
  }

  int integer(const char* key, int lo, int hi) const {
    const flexbuffers::Reference r = field(key);
    if (!r.IsIntOrUint()) fail(where_, std::string("option '") + key + "' is not an integer");
    const int64_t v = r.AsInt64();
    if (v < lo || v > hi)
      fail(where_, std::string("option '") + key + "' = " + std::to_string(v) + " is outside [" + std::to_string(lo) +
                       ", " + std::to_string(hi) + "]");
    return int(v);
  }
  float real(const char* key, float lo, float hi) const {
    const flexbuffers::Reference r = field(key);
    if (!r.IsNumeric()) fail(where_, std::string("option '") + key + "' is not a number");
    const double v = r.AsDouble();
    if (!std::isfinite(v) || v < lo || v > hi)
      fail(where_, std::string("option '") + key + "' = " + std::to_string(v) + " is out of range");
    return float(v);
  }
  std::vector<int32_t> integers(const char* key, int lo, int hi) const {
    const flexbuffers::Reference r = field(key);
    if (!r.IsAnyVector()) fail(where_, std::string("option '") + key + "' is not a vector");
    std::vector<int32_t> out;
    auto take = [&](const flexbuffers::Reference& e) {
      if (!e.IsIntOrUint()) fail(where_, std::string("option '") + key + "' holds a value that is not an integer");
      const int64_t v = e.AsInt64();
      if (v < lo || v > hi) fail(where_, std::string("option '") + key + "' holds " + std::to_string(v) + ", out of range");
      out.push_back(int32_t(v));
    };
    // The converter writes int vectors typed; a FlexBuffer may also hold
    // them untyped or fixed-length.
    auto each = [&](const auto& v) {
      for (std::size_t i = 0; i < v.size(); ++i) take(v[i]);
    };
    if (r.IsTypedVector()) each(r.AsTypedVector());
    else if (r.IsFixedTypedVector()) each(r.AsFixedTypedVector());
    else each(r.AsVector());
    return out;
  }

 private:
  flexbuffers::Reference field(const char* key) const {
    const flexbuffers::Reference r = map_[key];
    if (r.IsNull()) fail(where_, std::string("option '") + key + "' is missing");
    return r;
  }

  const std::string where_;
  flexbuffers::Map map_ = flexbuffers::Map::EmptyMap();
};

constexpr int kMaxCrop = 4096;        // output sizes beyond this are no face crop
constexpr int kMaxLandmark = 1 << 20;  // landmark indices (checked against the tensor when recorded)

}  // namespace

bool mediapipe_operator(const std::string& name, OpCode& code) {
  if (name == "Landmarks2TransformMatrix") code = OpCode::landmarks_to_transform_matrix;
  else if (name == "TransformTensorBilinear") code = OpCode::transform_tensor_bilinear;
  else if (name == "TransformLandmarks") code = OpCode::transform_landmarks;
  else return false;
  return true;
}

OpOptions read_mediapipe_options(OpCode code, int32_t version, const uint8_t* bytes, std::size_t size,
                                 const std::string& where) {
  // Version 1 of these operators has other conventions (pixel corners, a
  // landmark scale); face_landmark_with_attention uses version 2 throughout.
  if (version != 2) fail(where, "version " + std::to_string(version) + " is not supported (only version 2)");
  OpOptions o;
  if (code == OpCode::transform_landmarks) {
    // Version 2 has no options; a buffer, where present, must still be sound.
    if (bytes && size) FlexOptions check(bytes, size, where);
    return o;
  }
  const FlexOptions f(bytes, size, where);
  o.output_w = f.integer("output_width", 1, kMaxCrop);
  o.output_h = f.integer("output_height", 1, kMaxCrop);
  if (code == OpCode::landmarks_to_transform_matrix) {
    o.left_rotation_idx = f.integer("left_rotation_idx", 0, kMaxLandmark);
    o.right_rotation_idx = f.integer("right_rotation_idx", 0, kMaxLandmark);
    o.scale_x = f.real("scale_x", 1e-3f, 1e3f);
    o.scale_y = f.real("scale_y", 1e-3f, 1e3f);
    o.target_rotation = f.real("target_rotation_radians", -100.f, 100.f);
    o.subset_idxs = f.integers("subset_idxs", 0, kMaxLandmark);
    if (o.subset_idxs.empty()) fail(where, "option 'subset_idxs' is empty");
  }
  return o;
}

}  // namespace vkm::formats::tflite
