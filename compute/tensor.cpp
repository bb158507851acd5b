#include "compute/tensor.hpp"

#include <algorithm>
#include <cstring>
#include <utility>

#include "compute/context.hpp"
#include "compute/error.hpp"

namespace vkm {
namespace {

// A temporary host-visible buffer for transfers to and from device-only memory.
struct Staging {
  Staging(Context& ctx, std::size_t bytes) : ctx(ctx) {
    VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    info.size = bytes;
    info.usage = VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
    check_vk(vkCreateBuffer(ctx.device().handle(), &info, nullptr, &buffer), "vkCreateBuffer (staging)");
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(ctx.device().handle(), buffer, &req);
    allocation = ctx.memory().allocate(req, MemoryUsage::staging);
    check_vk(vkBindBufferMemory(ctx.device().handle(), buffer, allocation.memory, allocation.offset),
             "vkBindBufferMemory (staging)");
  }
  ~Staging() {
    vkDestroyBuffer(ctx.device().handle(), buffer, nullptr);
    ctx.memory().release(allocation);
  }
  Context& ctx;
  VkBuffer buffer = VK_NULL_HANDLE;
  Allocation allocation;
};

}  // namespace

Tensor::Tensor(Context& context, std::size_t bytes) : context_(&context), bytes_(bytes) {
  VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  info.size = std::max<std::size_t>(bytes, 4);  // Vulkan has no empty buffers
  info.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT |
               VK_BUFFER_USAGE_TRANSFER_SRC_BIT |
               VK_BUFFER_USAGE_TRANSFER_DST_BIT | VK_BUFFER_USAGE_VERTEX_BUFFER_BIT |
               VK_BUFFER_USAGE_INDEX_BUFFER_BIT;
  VkDevice device = context.device().handle();
  check_vk(vkCreateBuffer(device, &info, nullptr, &buffer_), "vkCreateBuffer");
  VkMemoryRequirements req;
  vkGetBufferMemoryRequirements(device, buffer_, &req);
  try {
    allocation_ = context.memory().allocate(req, MemoryUsage::device);
    check_vk(vkBindBufferMemory(device, buffer_, allocation_.memory, allocation_.offset), "vkBindBufferMemory");
  } catch (...) {
    release();
    throw;
  }
}

Tensor::~Tensor() { release(); }

Tensor::Tensor(Tensor&& other) noexcept
    : context_(other.context_),
      buffer_(std::exchange(other.buffer_, VK_NULL_HANDLE)),
      bytes_(std::exchange(other.bytes_, 0)),
      allocation_(std::exchange(other.allocation_, Allocation{})) {}

Tensor& Tensor::operator=(Tensor&& other) noexcept {
  if (this != &other) {
    release();
    context_ = other.context_;
    buffer_ = std::exchange(other.buffer_, VK_NULL_HANDLE);
    bytes_ = std::exchange(other.bytes_, 0);
    allocation_ = std::exchange(other.allocation_, Allocation{});
  }
  return *this;
}

void Tensor::release() {
  if (!context_) return;
  if (buffer_ != VK_NULL_HANDLE) vkDestroyBuffer(context_->device().handle(), buffer_, nullptr);
  context_->memory().release(allocation_);
  buffer_ = VK_NULL_HANDLE;
  allocation_ = Allocation{};
}

void Tensor::check_range(std::size_t bytes, std::size_t offset) const {
  if (offset > bytes_ || bytes > bytes_ - offset)
    throw Error("tensor access of " + std::to_string(bytes) + " bytes at offset " + std::to_string(offset) +
                " is outside the tensor (" + std::to_string(bytes_) + " bytes)");
}

void Tensor::write(const void* data, std::size_t bytes, std::size_t offset) {
  check_range(bytes, offset);
  if (bytes == 0) return;
  if (allocation_.mapped) {
    std::memcpy(allocation_.mapped + offset, data, bytes);
    return;
  }
  Staging staging(*context_, bytes);
  std::memcpy(staging.allocation.mapped, data, bytes);
  context_->device().run_now([&](VkCommandBuffer cb) {
    VkBufferCopy region{0, offset, bytes};
    vkCmdCopyBuffer(cb, staging.buffer, buffer_, 1, &region);
    // Make the copy visible to the kernels of later submissions.
    VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    barrier.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    barrier.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT;
    vkCmdPipelineBarrier(cb, VK_PIPELINE_STAGE_TRANSFER_BIT,
                         VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 1, &barrier, 0,
                         nullptr, 0, nullptr);
  });
}

void Tensor::read(void* data, std::size_t bytes, std::size_t offset) const {
  check_range(bytes, offset);
  if (bytes == 0) return;
  if (allocation_.mapped) {
    std::memcpy(data, allocation_.mapped + offset, bytes);
    return;
  }
  Staging staging(*context_, bytes);
  context_->device().run_now([&](VkCommandBuffer cb) {
    VkBufferCopy region{offset, 0, bytes};
    vkCmdCopyBuffer(cb, buffer_, staging.buffer, 1, &region);
    VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    barrier.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    barrier.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    vkCmdPipelineBarrier(cb, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &barrier, 0,
                         nullptr, 0, nullptr);
  });
  std::memcpy(data, staging.allocation.mapped, bytes);
}

}  // namespace vkm
