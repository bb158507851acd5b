#pragma once
// How TFLite's NHWC tensors live in the engine: rank-4 activations as
// [C][N][H][W] (compute/layout_ops.hpp; N = 1 but where a network runs a
// batch), every other tensor row-major as TFLite orders it; and TFLite's
// SAME / VALID padding.
#include <cstdint>
#include <vector>

#include "compute/layout_ops.hpp"
#include "models/formats/tflite_model.hpp"

namespace vkm::models::tflite {

inline bool is_chw(const formats::tflite::TensorInfo& t) { return t.shape.size() == 4; }
inline Chw chw_of(const formats::tflite::TensorInfo& t) {
  return {uint32_t(t.shape[3]), uint32_t(t.shape[1]), uint32_t(t.shape[2]), uint32_t(t.shape[0])};
}
// Whether [C][N][H][W] and [N][H][W][C] hold the same sequence of values.
inline bool layouts_agree(const formats::tflite::TensorInfo& t) {
  return !is_chw(t) || t.shape[3] == 1 || t.shape[0] * t.shape[1] * t.shape[2] == 1;
}

std::vector<float> hwc_to_chw(const std::vector<float>& v, Chw s);
std::vector<float> chw_to_hwc(const std::vector<float>& v, Chw s);
// NHWC -> channel quads [ceil(C/4)][N][H][W][4], zeros past the last channel.
std::vector<float> hwc_to_c4(const std::vector<float>& v, Chw s);

// TFLite's SAME / VALID padding of one dimension: (before, after) and the output size.
struct Padding1d {
  uint32_t before = 0, after = 0, out = 0;
};
Padding1d pad_1d(formats::tflite::Padding padding, uint32_t in, uint32_t k, uint32_t stride, uint32_t dilation);

}  // namespace vkm::models::tflite
