#pragma once
// The meshes drawn on the host, for CPU Vulkan devices: what the Vulkan
// pipeline draws (mesh_shading.hpp), with its conventions (pixel centres at
// +0.5, a depth test keeping the smallest z, shades interpolated across each
// triangle), without the driver's graphics compiler. On lavapipe that
// compiler is the CPU's anyway, costs start-up time, and at 16 lanes (LLVM 15
// on AMD Zen 5) crashes on vertex shaders that do arithmetic with literal
// constants and on 8-bit colour attachments: a driver bug that a shader
// drawing our overlay cannot avoid.
#include <opencv2/core.hpp>

#include <vector>

#include "host/render/mesh_shading.hpp"

namespace vkm::host::render {

// BGRA 8-bit image of the meshes; alpha 0 where nothing was drawn.
cv::Mat rasterize_on_cpu(const std::vector<MeshVertices>& meshes, const MeshFaces& faces, int width, int height);

}  // namespace vkm::host::render
