#pragma once
// Off-screen rendering of posed meshes: on GPUs with the Vulkan graphics
// pipeline (a colour and a depth attachment of the frame's size, one draw per
// mesh, the image read back for compositing over the frame); on CPU devices
// (lavapipe) by the host rasterizer, which draws the same image
// (cpu_rasterizer.hpp says why). VKMOCAP_RENDERER=cpu|vulkan chooses either.
// Meshes come in image coordinates (x, y pixels; z relative depth).
#include <vulkan/vulkan.h>

#include <opencv2/core.hpp>

#include <Eigen/Dense>

#include <vector>

#include "host/render/mesh_shading.hpp"

namespace vkm {
class Context;
}

namespace vkm::host::render {

enum class RenderPath { vulkan, cpu };

// VKMOCAP_RENDERER when set, else the host rasterizer on CPU devices and Vulkan elsewhere.
RenderPath default_render_path(const Context& context);

class MeshRenderer {
 public:
  MeshRenderer(Context& context, int width, int height);
  MeshRenderer(Context& context, int width, int height, RenderPath path);
  ~MeshRenderer();
  MeshRenderer(const MeshRenderer&) = delete;
  MeshRenderer& operator=(const MeshRenderer&) = delete;

  int width() const { return width_; }
  int height() const { return height_; }
  RenderPath path() const { return path_; }
  // BGRA 8-bit image of the meshes; alpha 0 where nothing was drawn.
  cv::Mat render(const std::vector<MeshVertices>& meshes, const MeshFaces& faces);

 private:
  void create_targets();
  void create_pipeline();

  Context& ctx_;
  VkDevice device_;
  int width_, height_;
  RenderPath path_;
  VkImage color_ = VK_NULL_HANDLE, depth_ = VK_NULL_HANDLE;
  VkDeviceMemory color_memory_ = VK_NULL_HANDLE, depth_memory_ = VK_NULL_HANDLE;
  VkImageView color_view_ = VK_NULL_HANDLE, depth_view_ = VK_NULL_HANDLE;
  VkRenderPass render_pass_ = VK_NULL_HANDLE;
  VkFramebuffer framebuffer_ = VK_NULL_HANDLE;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
  VkShaderModule vert_ = VK_NULL_HANDLE, frag_ = VK_NULL_HANDLE;
};

}  // namespace vkm::host::render
