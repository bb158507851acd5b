#include "compute/memory_pool.hpp"

#include <algorithm>

#include "compute/device.hpp"
#include "compute/error.hpp"

namespace vkm {
namespace {

VkDeviceSize align_up(VkDeviceSize v, VkDeviceSize a) { return (v + a - 1) / a * a; }

}  // namespace

MemoryPool::MemoryPool(const Device& device, VkDeviceSize block_size)
    : device_(device), block_size_(block_size) {}

MemoryPool::~MemoryPool() {
  for (Block& block : blocks_) {
    if (block.memory == VK_NULL_HANDLE) continue;
    if (block.mapped) vkUnmapMemory(device_.handle(), block.memory);
    vkFreeMemory(device_.handle(), block.memory, nullptr);
  }
}

uint32_t MemoryPool::memory_type(uint32_t allowed_bits, MemoryUsage usage) const {
  const auto& props = device_.memory_properties();
  const VkMemoryPropertyFlags host = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
  // Preferences in order; the first type that is allowed and has the flags wins.
  std::vector<VkMemoryPropertyFlags> wanted;
  if (usage == MemoryUsage::staging) {
    wanted = {host | VK_MEMORY_PROPERTY_HOST_CACHED_BIT, host};
  } else if (device_.info().unified_memory) {
    // lavapipe and integrated GPUs: kernels read host-mapped memory directly.
    wanted = {VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT | host, host};
  } else {
    wanted = {VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, 0};
  }
  for (VkMemoryPropertyFlags flags : wanted)
    for (uint32_t t = 0; t < props.memoryTypeCount; ++t)
      if ((allowed_bits & (1u << t)) && (props.memoryTypes[t].propertyFlags & flags) == flags) return t;
  throw Error("no suitable Vulkan memory type for a buffer");
}

int MemoryPool::new_block(uint32_t type, VkDeviceSize size) {
  Block block;
  block.type = type;
  block.size = size;
  VkMemoryAllocateInfo info{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  info.allocationSize = size;
  info.memoryTypeIndex = type;
  check_vk(vkAllocateMemory(device_.handle(), &info, nullptr, &block.memory),
           ("vkAllocateMemory (" + std::to_string(size >> 20) + " MiB)").c_str());
  if (device_.memory_properties().memoryTypes[type].propertyFlags & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT) {
    void* p = nullptr;
    check_vk(vkMapMemory(device_.handle(), block.memory, 0, VK_WHOLE_SIZE, 0, &p), "vkMapMemory");
    block.mapped = static_cast<std::byte*>(p);
  }
  block.free_ranges[0] = size;
  blocks_.push_back(std::move(block));
  return static_cast<int>(blocks_.size() - 1);
}

bool MemoryPool::take_range(Block& block, VkDeviceSize size, VkDeviceSize alignment, VkDeviceSize& offset) {
  for (auto it = block.free_ranges.begin(); it != block.free_ranges.end(); ++it) {
    VkDeviceSize start = align_up(it->first, alignment);
    VkDeviceSize end = it->first + it->second;
    if (start + size > end) continue;
    VkDeviceSize range_start = it->first;
    block.free_ranges.erase(it);
    if (start > range_start) block.free_ranges[range_start] = start - range_start;
    if (end > start + size) block.free_ranges[start + size] = end - (start + size);
    offset = start;
    return true;
  }
  return false;
}

Allocation MemoryPool::allocate(const VkMemoryRequirements& req, MemoryUsage usage) {
  std::lock_guard lock(mutex_);
  uint32_t type = memory_type(req.memoryTypeBits, usage);
  VkDeviceSize alignment = std::max<VkDeviceSize>(
      {req.alignment, device_.info().min_storage_buffer_offset_alignment, 256});
  VkDeviceSize size = align_up(req.size, alignment);
  Allocation a;
  a.size = size;
  for (std::size_t b = 0; b < blocks_.size(); ++b) {
    Block& block = blocks_[b];
    if (block.memory == VK_NULL_HANDLE || block.type != type) continue;
    if (take_range(block, size, alignment, a.offset)) {
      a.block = static_cast<int>(b);
      break;
    }
  }
  if (a.block < 0) {
    a.block = new_block(type, std::max(block_size_, size));
    take_range(blocks_[a.block], size, alignment, a.offset);
  }
  Block& block = blocks_[a.block];
  a.memory = block.memory;
  a.mapped = block.mapped ? block.mapped + a.offset : nullptr;
  used_ += size;
  return a;
}

void MemoryPool::release(const Allocation& a) {
  if (a.block < 0) return;
  std::lock_guard lock(mutex_);
  Block& block = blocks_[a.block];
  auto [it, inserted] = block.free_ranges.emplace(a.offset, a.size);
  // Coalesce with the following and the preceding free range.
  auto next = std::next(it);
  if (next != block.free_ranges.end() && it->first + it->second == next->first) {
    it->second += next->second;
    block.free_ranges.erase(next);
  }
  if (it != block.free_ranges.begin()) {
    auto prev = std::prev(it);
    if (prev->first + prev->second == it->first) {
      prev->second += it->second;
      block.free_ranges.erase(it);
    }
  }
  used_ -= a.size;
}

std::size_t MemoryPool::block_count() const {
  std::lock_guard lock(mutex_);
  return blocks_.size();
}

VkDeviceSize MemoryPool::reserved_bytes() const {
  std::lock_guard lock(mutex_);
  VkDeviceSize total = 0;
  for (const Block& b : blocks_) total += b.size;
  return total;
}

VkDeviceSize MemoryPool::used_bytes() const {
  std::lock_guard lock(mutex_);
  return used_;
}

}  // namespace vkm
