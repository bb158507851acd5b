#pragma once
// Sub-allocation of device memory: tensors take aligned ranges of large
// VkDeviceMemory blocks, so hundreds of tensors cost a handful of
// vkAllocateMemory calls (drivers limit the count, and each call is slow).
#include <vulkan/vulkan.h>

#include <cstddef>
#include <map>
#include <mutex>
#include <vector>

namespace vkm {

class Device;

enum class MemoryUsage {
  device,   // fastest for kernels; host access through staging unless unified
  staging,  // host-visible, coherent; for transfers on discrete GPUs
};

struct Allocation {
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkDeviceSize offset = 0;
  VkDeviceSize size = 0;
  std::byte* mapped = nullptr;  // non-null when the memory is host-visible
  int block = -1;
};

class MemoryPool {
 public:
  explicit MemoryPool(const Device& device, VkDeviceSize block_size = VkDeviceSize(64) << 20);
  ~MemoryPool();
  MemoryPool(const MemoryPool&) = delete;
  MemoryPool& operator=(const MemoryPool&) = delete;

  Allocation allocate(const VkMemoryRequirements& requirements, MemoryUsage usage);
  void release(const Allocation& allocation);

  std::size_t block_count() const;
  VkDeviceSize reserved_bytes() const;
  VkDeviceSize used_bytes() const;

 private:
  struct Block {
    VkDeviceMemory memory = VK_NULL_HANDLE;
    uint32_t type = 0;
    VkDeviceSize size = 0;
    std::byte* mapped = nullptr;
    std::map<VkDeviceSize, VkDeviceSize> free_ranges;  // offset -> size, coalesced
  };

  uint32_t memory_type(uint32_t allowed_bits, MemoryUsage usage) const;
  bool take_range(Block& block, VkDeviceSize size, VkDeviceSize alignment, VkDeviceSize& offset);
  int new_block(uint32_t type, VkDeviceSize size);

  const Device& device_;
  VkDeviceSize block_size_;
  mutable std::mutex mutex_;
  std::vector<Block> blocks_;
  VkDeviceSize used_ = 0;
};

}  // namespace vkm
