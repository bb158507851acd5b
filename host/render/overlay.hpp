#pragma once
// The picture of a result: the input frame and, beside it, the posed meshes
// rendered with the Vulkan graphics pipeline (MeshRenderer) and blended over it.
#include <opencv2/core.hpp>

#include <vector>

#include "host/render/mesh_renderer.hpp"
#include "host/frame_result.hpp"

namespace vkm::host::render {

cv::Mat render_overlay(const cv::Mat& image, const std::vector<PersonResult>& people, const MeshFaces& faces,
                       MeshRenderer& renderer);

}  // namespace vkm::host::render
