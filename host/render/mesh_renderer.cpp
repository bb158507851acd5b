#include "host/render/mesh_renderer.hpp"

#include <algorithm>
#include <cstring>

#include "compute/context.hpp"
#include "compute/error.hpp"
#include "compute/shader_library.hpp"
#include "compute/tensor.hpp"
#include "host/render/cpu_rasterizer.hpp"
#include "shaders/shader_ids.hpp"

#include <opencv2/imgproc.hpp>

#include <cstdlib>
#include <string>

namespace vkm::host::render {
namespace {

constexpr VkFormat kColorFormat = VK_FORMAT_R8G8B8A8_UNORM;
constexpr VkFormat kDepthFormat = VK_FORMAT_D32_SFLOAT;

uint32_t memory_type(const Device& device, uint32_t bits, VkMemoryPropertyFlags wanted) {
  const auto& props = device.memory_properties();
  for (uint32_t t = 0; t < props.memoryTypeCount; ++t)
    if ((bits & (1u << t)) && (props.memoryTypes[t].propertyFlags & wanted) == wanted) return t;
  for (uint32_t t = 0; t < props.memoryTypeCount; ++t)
    if (bits & (1u << t)) return t;
  throw Error("renderer: no memory type for an image");
}

void make_image(const Device& device, VkFormat format, VkImageUsageFlags usage, int w, int h, VkImage& image,
                VkDeviceMemory& memory) {
  VkImageCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
  info.imageType = VK_IMAGE_TYPE_2D;
  info.format = format;
  info.extent = {uint32_t(w), uint32_t(h), 1};
  info.mipLevels = 1;
  info.arrayLayers = 1;
  info.samples = VK_SAMPLE_COUNT_1_BIT;
  info.tiling = VK_IMAGE_TILING_OPTIMAL;
  info.usage = usage;
  info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  check_vk(vkCreateImage(device.handle(), &info, nullptr, &image), "vkCreateImage");
  VkMemoryRequirements req;
  vkGetImageMemoryRequirements(device.handle(), image, &req);
  VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  alloc.allocationSize = req.size;
  alloc.memoryTypeIndex = memory_type(device, req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
  check_vk(vkAllocateMemory(device.handle(), &alloc, nullptr, &memory), "vkAllocateMemory (render target)");
  check_vk(vkBindImageMemory(device.handle(), image, memory, 0), "vkBindImageMemory");
}

VkImageView make_view(VkDevice device, VkImage image, VkFormat format, VkImageAspectFlags aspect) {
  VkImageViewCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
  info.image = image;
  info.viewType = VK_IMAGE_VIEW_TYPE_2D;
  info.format = format;
  info.subresourceRange = {aspect, 0, 1, 0, 1};
  VkImageView view = VK_NULL_HANDLE;
  check_vk(vkCreateImageView(device, &info, nullptr, &view), "vkCreateImageView");
  return view;
}

VkShaderModule module(VkDevice device, std::string_view name) {
  const auto& library = shaders::registry();
  auto it = library.find(name);
  if (it == library.end()) throw Error("no embedded shader " + std::string(name));
  VkShaderModuleCreateInfo info{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  info.codeSize = it->second.size_bytes();
  info.pCode = it->second.data();
  VkShaderModule m = VK_NULL_HANDLE;
  check_vk(vkCreateShaderModule(device, &info, nullptr, &m), "vkCreateShaderModule");
  return m;
}

}  // namespace

RenderPath default_render_path(const Context& ctx) {
  if (const char* forced = std::getenv("VKMOCAP_RENDERER")) {
    const std::string path = forced;
    if (path == "cpu") return RenderPath::cpu;
    if (path == "vulkan") return RenderPath::vulkan;
    throw Error("VKMOCAP_RENDERER must be cpu or vulkan, got '" + path + "'");
  }
  return ctx.device().is_cpu() ? RenderPath::cpu : RenderPath::vulkan;
}

MeshRenderer::MeshRenderer(Context& ctx, int width, int height)
    : MeshRenderer(ctx, width, height, default_render_path(ctx)) {}

MeshRenderer::MeshRenderer(Context& ctx, int width, int height, RenderPath path)
    : ctx_(ctx), device_(ctx.device().handle()), width_(width), height_(height), path_(path) {
  if (width < 1 || height < 1) throw Error("renderer: empty frame");
  if (path_ == RenderPath::cpu) return;
  create_targets();
  create_pipeline();
}

MeshRenderer::~MeshRenderer() {
  if (path_ == RenderPath::cpu) return;
  vkDeviceWaitIdle(device_);
  vkDestroyPipeline(device_, pipeline_, nullptr);
  vkDestroyPipelineLayout(device_, layout_, nullptr);
  vkDestroyShaderModule(device_, vert_, nullptr);
  vkDestroyShaderModule(device_, frag_, nullptr);
  vkDestroyFramebuffer(device_, framebuffer_, nullptr);
  vkDestroyRenderPass(device_, render_pass_, nullptr);
  vkDestroyImageView(device_, color_view_, nullptr);
  vkDestroyImageView(device_, depth_view_, nullptr);
  vkDestroyImage(device_, color_, nullptr);
  vkDestroyImage(device_, depth_, nullptr);
  vkFreeMemory(device_, color_memory_, nullptr);
  vkFreeMemory(device_, depth_memory_, nullptr);
}

void MeshRenderer::create_targets() {
  const Device& device = ctx_.device();
  make_image(device, kColorFormat, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT, width_,
             height_, color_, color_memory_);
  make_image(device, kDepthFormat, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT, width_, height_, depth_, depth_memory_);
  color_view_ = make_view(device_, color_, kColorFormat, VK_IMAGE_ASPECT_COLOR_BIT);
  depth_view_ = make_view(device_, depth_, kDepthFormat, VK_IMAGE_ASPECT_DEPTH_BIT);

  VkAttachmentDescription attachments[2] = {};
  attachments[0].format = kColorFormat;
  attachments[0].samples = VK_SAMPLE_COUNT_1_BIT;
  attachments[0].loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
  attachments[0].storeOp = VK_ATTACHMENT_STORE_OP_STORE;
  attachments[0].stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
  attachments[0].stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  attachments[0].initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  attachments[0].finalLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
  attachments[1] = attachments[0];
  attachments[1].format = kDepthFormat;
  attachments[1].storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  attachments[1].finalLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
  VkAttachmentReference color_ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
  VkAttachmentReference depth_ref{1, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
  VkSubpassDescription subpass{};
  subpass.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
  subpass.colorAttachmentCount = 1;
  subpass.pColorAttachments = &color_ref;
  subpass.pDepthStencilAttachment = &depth_ref;
  // The colour is copied out after the pass: order those writes before the transfer.
  VkSubpassDependency dependency{};
  dependency.srcSubpass = 0;
  dependency.dstSubpass = VK_SUBPASS_EXTERNAL;
  dependency.srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  dependency.dstStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT;
  dependency.srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  dependency.dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
  VkRenderPassCreateInfo rp{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
  rp.attachmentCount = 2;
  rp.pAttachments = attachments;
  rp.subpassCount = 1;
  rp.pSubpasses = &subpass;
  rp.dependencyCount = 1;
  rp.pDependencies = &dependency;
  check_vk(vkCreateRenderPass(device_, &rp, nullptr, &render_pass_), "vkCreateRenderPass");
  VkImageView views[2] = {color_view_, depth_view_};
  VkFramebufferCreateInfo fb{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
  fb.renderPass = render_pass_;
  fb.attachmentCount = 2;
  fb.pAttachments = views;
  fb.width = uint32_t(width_);
  fb.height = uint32_t(height_);
  fb.layers = 1;
  check_vk(vkCreateFramebuffer(device_, &fb, nullptr, &framebuffer_), "vkCreateFramebuffer");
}

void MeshRenderer::create_pipeline() {
  vert_ = module(device_, shaders::id::mesh_vert);
  frag_ = module(device_, shaders::id::mesh_frag);
  VkPushConstantRange push{VK_SHADER_STAGE_VERTEX_BIT, 0, 16};
  VkPipelineLayoutCreateInfo li{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  li.pushConstantRangeCount = 1;
  li.pPushConstantRanges = &push;
  check_vk(vkCreatePipelineLayout(device_, &li, nullptr, &layout_), "vkCreatePipelineLayout");

  VkPipelineShaderStageCreateInfo stages[2] = {{VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO},
                                               {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO}};
  stages[0].stage = VK_SHADER_STAGE_VERTEX_BIT, stages[0].module = vert_, stages[0].pName = "main";
  stages[1].stage = VK_SHADER_STAGE_FRAGMENT_BIT, stages[1].module = frag_, stages[1].pName = "main";
  VkVertexInputBindingDescription binding{0, 6 * sizeof(float), VK_VERTEX_INPUT_RATE_VERTEX};
  VkVertexInputAttributeDescription attrs[2] = {{0, 0, VK_FORMAT_R32G32B32_SFLOAT, 0},
                                                {1, 0, VK_FORMAT_R32G32B32_SFLOAT, 3 * sizeof(float)}};
  VkPipelineVertexInputStateCreateInfo vi{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
  vi.vertexBindingDescriptionCount = 1;
  vi.pVertexBindingDescriptions = &binding;
  vi.vertexAttributeDescriptionCount = 2;
  vi.pVertexAttributeDescriptions = attrs;
  VkPipelineInputAssemblyStateCreateInfo ia{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
  ia.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
  VkViewport viewport{0, 0, float(width_), float(height_), 0, 1};
  VkRect2D scissor{{0, 0}, {uint32_t(width_), uint32_t(height_)}};
  VkPipelineViewportStateCreateInfo vp{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
  vp.viewportCount = 1, vp.pViewports = &viewport, vp.scissorCount = 1, vp.pScissors = &scissor;
  VkPipelineRasterizationStateCreateInfo rs{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
  rs.polygonMode = VK_POLYGON_MODE_FILL;
  rs.cullMode = VK_CULL_MODE_NONE;  // the depth test decides; winding flips with the image's y axis
  rs.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
  rs.lineWidth = 1;
  VkPipelineMultisampleStateCreateInfo ms{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
  ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
  VkPipelineDepthStencilStateCreateInfo ds{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
  ds.depthTestEnable = VK_TRUE, ds.depthWriteEnable = VK_TRUE, ds.depthCompareOp = VK_COMPARE_OP_LESS;
  VkPipelineColorBlendAttachmentState blend{};
  blend.colorWriteMask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT | VK_COLOR_COMPONENT_A_BIT;
  VkPipelineColorBlendStateCreateInfo cb{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
  cb.attachmentCount = 1, cb.pAttachments = &blend;
  VkGraphicsPipelineCreateInfo info{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
  info.stageCount = 2, info.pStages = stages;
  info.pVertexInputState = &vi, info.pInputAssemblyState = &ia, info.pViewportState = &vp;
  info.pRasterizationState = &rs, info.pMultisampleState = &ms, info.pDepthStencilState = &ds;
  info.pColorBlendState = &cb, info.layout = layout_, info.renderPass = render_pass_, info.subpass = 0;
  check_vk(vkCreateGraphicsPipelines(device_, ctx_.device().pipeline_cache(), 1, &info, nullptr, &pipeline_),
           "vkCreateGraphicsPipelines");
}

cv::Mat MeshRenderer::render(const std::vector<MeshVertices>& meshes, const MeshFaces& faces) {
  if (path_ == RenderPath::cpu) return rasterize_on_cpu(meshes, faces, width_, height_);
  // Interleaved (position, normal) per vertex; normals from the adjacent faces.
  float z_near = 1e30f, z_far = -1e30f;
  std::vector<Tensor> vertex_buffers;
  for (const MeshVertices& v : meshes) {
    const MeshVertices normals = vertex_normals(v, faces);
    std::vector<float> data(std::size_t(v.rows()) * 6);
    for (Eigen::Index i = 0; i < v.rows(); ++i) {
      for (int c = 0; c < 3; ++c) data[6 * i + c] = v(i, c), data[6 * i + 3 + c] = normals(i, c);
      z_near = std::min(z_near, v(i, 2)), z_far = std::max(z_far, v(i, 2));
    }
    vertex_buffers.push_back(Tensor::from<float>(ctx_, data));
  }
  std::vector<uint32_t> indices(faces.data(), faces.data() + faces.size());
  Tensor index_buffer = Tensor::from<uint32_t>(ctx_, indices);
  Tensor readback(ctx_, std::size_t(width_) * height_ * 4);
  const float margin = std::max(1e-3f, 0.01f * (z_far - z_near));
  const float push[4] = {float(width_), float(height_), z_near - margin, z_far + margin};

  ctx_.device().run_now([&](VkCommandBuffer cb) {
    VkClearValue clears[2];
    clears[0].color = {{0, 0, 0, 0}};
    clears[1].depthStencil = {1.0f, 0};
    VkRenderPassBeginInfo begin{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    begin.renderPass = render_pass_;
    begin.framebuffer = framebuffer_;
    begin.renderArea = {{0, 0}, {uint32_t(width_), uint32_t(height_)}};
    begin.clearValueCount = 2;
    begin.pClearValues = clears;
    vkCmdBeginRenderPass(cb, &begin, VK_SUBPASS_CONTENTS_INLINE);
    vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline_);
    vkCmdPushConstants(cb, layout_, VK_SHADER_STAGE_VERTEX_BIT, 0, sizeof push, push);
    vkCmdBindIndexBuffer(cb, index_buffer.buffer(), 0, VK_INDEX_TYPE_UINT32);
    for (const Tensor& vb : vertex_buffers) {
      VkBuffer buffer = vb.buffer();
      VkDeviceSize offset = 0;
      vkCmdBindVertexBuffers(cb, 0, 1, &buffer, &offset);
      vkCmdDrawIndexed(cb, uint32_t(indices.size()), 1, 0, 0, 0);
    }
    vkCmdEndRenderPass(cb);
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {uint32_t(width_), uint32_t(height_), 1};
    vkCmdCopyImageToBuffer(cb, color_, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback.buffer(), 1, &region);
    VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    barrier.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    barrier.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    vkCmdPipelineBarrier(cb, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &barrier, 0, nullptr, 0,
                         nullptr);
  });
  cv::Mat rgba(height_, width_, CV_8UC4);
  readback.read(rgba.data, std::size_t(width_) * height_ * 4);
  cv::Mat bgra;
  cv::cvtColor(rgba, bgra, cv::COLOR_RGBA2BGRA);
  return bgra;
}

}  // namespace vkm::host::render
