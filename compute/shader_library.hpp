#pragma once
// The SPIR-V modules compiled from shaders/*.comp and embedded at build time.
#include <cstdint>
#include <map>
#include <span>
#include <string>

namespace vkm::shaders {

// Name (the .comp file name without extension) -> SPIR-V words.
const std::map<std::string, std::span<const std::uint32_t>, std::less<>>& registry();

}  // namespace vkm::shaders
