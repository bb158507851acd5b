#pragma once
// The kernels' float quotients (shaders/quotient.glsl): floor(a / b) through
// a float division is exact for a below this, so kernels that split an index
// with quotient() refuse larger grids and callers keep such tensors off them.
#include <cstdint>

namespace vkm {

inline constexpr uint64_t kFloatQuotientLimit = uint64_t(1) << 22;

}  // namespace vkm
