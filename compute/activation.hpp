#pragma once
#include <cstdint>

namespace vkm {

// Matches shaders/activation.glsl. prelu (x < 0: slope * x, one slope per
// output channel) needs the slopes, which only the GEMM epilogue (Gemm, and
// Conv2d on its GEMM path) takes; record_prelu is the standalone kernel.
enum class Activation : uint32_t { none = 0, relu = 1, relu6 = 2, sigmoid = 3, prelu = 4 };

}  // namespace vkm
