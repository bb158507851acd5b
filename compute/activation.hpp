#pragma once
#include <cstdint>

namespace vkm {

// Matches shaders/activation.glsl.
enum class Activation : uint32_t { none = 0, relu = 1, relu6 = 2, sigmoid = 3 };

}  // namespace vkm
