#include "models/tflite/layout.hpp"

#include <algorithm>

namespace vkm::models::tflite {

std::vector<float> hwc_to_chw(const std::vector<float>& v, Chw s) {
  std::vector<float> out(v.size());
  const std::size_t pixels = s.pixels();
  for (uint32_t c = 0; c < s.c; ++c)
    for (std::size_t i = 0; i < pixels; ++i) out[c * pixels + i] = v[i * s.c + c];
  return out;
}

std::vector<float> hwc_to_c4(const std::vector<float>& v, Chw s) {
  std::vector<float> out(s.quad_floats(), 0.f);
  const std::size_t pixels = s.pixels();
  for (std::size_t i = 0; i < pixels; ++i)
    for (uint32_t c = 0; c < s.c; ++c) out[((c / 4) * pixels + i) * 4 + c % 4] = v[i * s.c + c];
  return out;
}

std::vector<float> chw_to_hwc(const std::vector<float>& v, Chw s) {
  std::vector<float> out(v.size());
  const std::size_t pixels = s.pixels();
  for (uint32_t c = 0; c < s.c; ++c)
    for (std::size_t i = 0; i < pixels; ++i) out[i * s.c + c] = v[c * pixels + i];
  return out;
}

Padding1d pad_1d(formats::tflite::Padding padding, uint32_t in, uint32_t k, uint32_t stride, uint32_t dilation) {
  const uint32_t effective = (k - 1) * dilation + 1;
  Padding1d p;
  if (padding == formats::tflite::Padding::same) {
    p.out = (in + stride - 1) / stride;
    const int64_t total = std::max<int64_t>(int64_t(p.out - 1) * stride + effective - in, 0);
    p.before = uint32_t(total / 2), p.after = uint32_t(total - total / 2);
  } else {
    p.out = in >= effective ? (in - effective) / stride + 1 : 0;
  }
  return p;
}

}  // namespace vkm::models::tflite
