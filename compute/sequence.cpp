#include "compute/sequence.hpp"

#include <algorithm>
#include <map>

#include "compute/context.hpp"
#include "compute/device.hpp"
#include "compute/error.hpp"
#include "compute/kernel.hpp"
#include "compute/tensor.hpp"

namespace vkm {
namespace {

constexpr uint32_t kSetsPerPool = 256;
constexpr uint32_t kQueriesPerPool = 512;
constexpr VkPipelineStageFlags kDeviceStages = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT;
constexpr VkAccessFlags kDeviceWrites = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
constexpr VkAccessFlags kDeviceAccesses =
    kDeviceWrites | VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_TRANSFER_READ_BIT;

}  // namespace

Groups spread_groups(const DeviceInfo& device, uint64_t invocations, uint32_t workgroup_size) {
  const uint64_t groups = (invocations + workgroup_size - 1) / workgroup_size;
  if (groups == 0) return {0, 1, 1};  // nothing to do: dispatch() records nothing
  const uint32_t gx = uint32_t(std::min<uint64_t>(groups, device.max_workgroup_count[0]));
  return {gx, uint32_t((groups + gx - 1) / gx), 1};
}

Sequence::Sequence(Context& context) : context_(context), profiling_(context.profiling()) {
  VkDevice device = context_.device().handle();
  VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  alloc.commandPool = context_.device().command_pool();
  alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  alloc.commandBufferCount = 1;
  check_vk(vkAllocateCommandBuffers(device, &alloc, &cb_), "vkAllocateCommandBuffers");
  VkFenceCreateInfo fence_info{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  check_vk(vkCreateFence(device, &fence_info, nullptr, &fence_), "vkCreateFence");
}

Sequence::~Sequence() {
  VkDevice device = context_.device().handle();
  // A sequence recorded but never submitted is freed while still recording:
  // ending it here would validate it against tensors its owner may already
  // have destroyed (members die before this one), and freeing is allowed in
  // any state but pending.
  destroy_owned_objects();
  vkDestroyFence(device, fence_, nullptr);
  vkFreeCommandBuffers(device, context_.device().command_pool(), 1, &cb_);
}

void Sequence::begin_if_needed() {
  if (ended_) throw Error("Sequence: already submitted; call reset() before recording more");
  if (recording_) return;
  VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  check_vk(vkBeginCommandBuffer(cb_, &begin), "vkBeginCommandBuffer");
  recording_ = true;
}

void Sequence::order_after_previous(const std::vector<VkBuffer>& reads, const std::vector<VkBuffer>& writes) {
  bool hazard = false;
  for (VkBuffer b : reads) hazard = hazard || written_.count(b);                   // read after write
  for (VkBuffer b : writes) hazard = hazard || written_.count(b) || read_.count(b);  // write after write/read
  if (hazard) {
    // One global memory barrier orders everything before it; on the drivers we
    // target it costs the same as per-buffer barriers and is never wrong.
    VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    barrier.srcAccessMask = kDeviceWrites;
    barrier.dstAccessMask = kDeviceAccesses;
    vkCmdPipelineBarrier(cb_, kDeviceStages, kDeviceStages, 0, 1, &barrier, 0, nullptr, 0, nullptr);
    written_.clear();
    read_.clear();
    ++barriers_;
  }
  read_.insert(reads.begin(), reads.end());
  written_.insert(writes.begin(), writes.end());
}

VkDescriptorSet Sequence::allocate_set(VkDescriptorSetLayout layout) {
  VkDevice device = context_.device().handle();
  for (int attempt = 0; attempt < 2; ++attempt) {
    if (!descriptor_pools_.empty()) {
      VkDescriptorSetAllocateInfo info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
      info.descriptorPool = descriptor_pools_.back();
      info.descriptorSetCount = 1;
      info.pSetLayouts = &layout;
      VkDescriptorSet set = VK_NULL_HANDLE;
      VkResult r = vkAllocateDescriptorSets(device, &info, &set);
      if (r == VK_SUCCESS) return set;
      if (r != VK_ERROR_OUT_OF_POOL_MEMORY && r != VK_ERROR_FRAGMENTED_POOL)
        check_vk(r, "vkAllocateDescriptorSets");
    }
    VkDescriptorPoolSize sizes[] = {{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, kSetsPerPool * 16},
                                    {VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, kSetsPerPool * 8}};
    VkDescriptorPoolCreateInfo pool_info{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pool_info.maxSets = kSetsPerPool;
    pool_info.poolSizeCount = 2;
    pool_info.pPoolSizes = sizes;
    VkDescriptorPool pool = VK_NULL_HANDLE;
    check_vk(vkCreateDescriptorPool(device, &pool_info, nullptr, &pool), "vkCreateDescriptorPool");
    descriptor_pools_.push_back(pool);
  }
  throw Error("Sequence: could not allocate a descriptor set");
}

void Sequence::timestamp(VkPipelineStageFlagBits stage) {
  if (queries_used_ % kQueriesPerPool == 0) {
    VkQueryPoolCreateInfo info{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    info.queryType = VK_QUERY_TYPE_TIMESTAMP;
    info.queryCount = kQueriesPerPool;
    VkQueryPool pool = VK_NULL_HANDLE;
    check_vk(vkCreateQueryPool(context_.device().handle(), &info, nullptr, &pool), "vkCreateQueryPool");
    query_pools_.push_back(pool);
    vkCmdResetQueryPool(cb_, pool, 0, kQueriesPerPool);
  }
  vkCmdWriteTimestamp(cb_, stage, query_pools_.back(), queries_used_ % kQueriesPerPool);
  ++queries_used_;
}

VkBufferView Sequence::texel_view(const Kernel& kernel, std::size_t b, const Binding& binding, VkDeviceSize range) {
  const DeviceInfo& info = context_.device().info();
  const std::string where = "kernel " + kernel.name() + ": texel binding " + std::to_string(b);
  if (binding.access != Access::read) throw Error(where + " can only be read");
  if (binding.texel_components != 1 && binding.texel_components != 4)
    throw Error(where + " has " + std::to_string(binding.texel_components) + " floats per texel (1 or 4)");
  const VkDeviceSize texel_bytes = 4ull * binding.texel_components;
  const VkDeviceSize texels = range / texel_bytes;
  if (texels == 0) throw Error(where + " holds less than one texel");
  if (texels > info.max_texel_buffer_elements)
    throw Error(where + " spans " + std::to_string(texels) + " texels, more than this device's maxTexelBufferElements (" +
                std::to_string(info.max_texel_buffer_elements) + ")");
  if (binding.offset % info.min_texel_buffer_offset_alignment != 0)
    throw Error(where + ": offset is not aligned to minTexelBufferOffsetAlignment");
  VkBufferViewCreateInfo view_info{VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO};
  view_info.buffer = binding.tensor->buffer();
  view_info.format = binding.texel_components == 4 ? VK_FORMAT_R32G32B32A32_SFLOAT : VK_FORMAT_R32_SFLOAT;
  view_info.offset = binding.offset;
  view_info.range = texels * texel_bytes;
  VkBufferView view = VK_NULL_HANDLE;
  check_vk(vkCreateBufferView(context_.device().handle(), &view_info, nullptr, &view), "vkCreateBufferView");
  buffer_views_.push_back(view);
  return view;
}

Sequence& Sequence::dispatch(Kernel& kernel, std::span<const Binding> bindings, std::span<const std::byte> push,
                             Groups groups, std::span<const uint32_t> specialization) {
  const DeviceInfo& info = context_.device().info();
  if (bindings.size() != kernel.binding_count())
    throw Error("kernel " + kernel.name() + " takes " + std::to_string(kernel.binding_count()) +
                " buffers, " + std::to_string(bindings.size()) + " given");
  if (push.size() > Kernel::kPushConstantBytes) throw Error("kernel " + kernel.name() + ": push constants too large");
  if (groups.x == 0 || groups.y == 0 || groups.z == 0) return *this;  // nothing to do
  if (groups.x > info.max_workgroup_count[0] || groups.y > info.max_workgroup_count[1] ||
      groups.z > info.max_workgroup_count[2])
    throw Error("kernel " + kernel.name() + ": workgroup count exceeds the device limit");
  VkPipeline pipeline = kernel.pipeline(specialization);
  begin_if_needed();

  VkDescriptorSet set = allocate_set(kernel.set_layout());
  std::vector<VkDescriptorBufferInfo> buffer_infos(bindings.size());
  std::vector<VkWriteDescriptorSet> writes(bindings.size());
  std::vector<VkBufferView> texel_views(bindings.size(), VK_NULL_HANDLE);
  std::vector<VkBuffer> reads, written;
  for (std::size_t b = 0; b < bindings.size(); ++b) {
    const Binding& binding = bindings[b];
    if (!binding.tensor) throw Error("kernel " + kernel.name() + ": binding " + std::to_string(b) + " is empty");
    VkDeviceSize size = std::max<VkDeviceSize>(binding.tensor->bytes(), 4);
    VkDeviceSize range = binding.range == VK_WHOLE_SIZE ? size - binding.offset : binding.range;
    if (binding.offset > size || range > size - binding.offset || range == 0)
      throw Error("kernel " + kernel.name() + ": binding " + std::to_string(b) + " is outside its tensor");
    writes[b] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    writes[b].dstSet = set;
    writes[b].dstBinding = static_cast<uint32_t>(b);
    writes[b].descriptorCount = 1;
    writes[b].descriptorType = kernel.binding_type(static_cast<uint32_t>(b));
    if (writes[b].descriptorType == VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER) {
      texel_views[b] = texel_view(kernel, b, binding, range);
      writes[b].pTexelBufferView = &texel_views[b];
    } else {
      if (range > info.max_storage_buffer_range)
        throw Error("kernel " + kernel.name() + ": binding " + std::to_string(b) + " spans " +
                    std::to_string(range) + " bytes, more than this device's maxStorageBufferRange (" +
                    std::to_string(info.max_storage_buffer_range) + "); split the tensor or bind a range");
      if (binding.offset % info.min_storage_buffer_offset_alignment != 0)
        throw Error("kernel " + kernel.name() + ": binding offset is not aligned to minStorageBufferOffsetAlignment");
      buffer_infos[b] = {binding.tensor->buffer(), binding.offset, range};
      writes[b].pBufferInfo = &buffer_infos[b];
    }
    if (binding.access != Access::write) reads.push_back(binding.tensor->buffer());
    if (binding.access != Access::read) written.push_back(binding.tensor->buffer());
  }
  vkUpdateDescriptorSets(context_.device().handle(), static_cast<uint32_t>(writes.size()), writes.data(), 0, nullptr);

  order_after_previous(reads, written);
  vkCmdBindPipeline(cb_, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline);
  vkCmdBindDescriptorSets(cb_, VK_PIPELINE_BIND_POINT_COMPUTE, kernel.layout(), 0, 1, &set, 0, nullptr);
  if (!push.empty()) {
    // The layout's range is always kPushConstantBytes; pad so that all of it is defined.
    std::byte padded[Kernel::kPushConstantBytes] = {};
    std::copy(push.begin(), push.end(), padded);
    vkCmdPushConstants(cb_, kernel.layout(), VK_SHADER_STAGE_COMPUTE_BIT, 0, Kernel::kPushConstantBytes, padded);
  }
  if (profiling_) timestamp(VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT);
  vkCmdDispatch(cb_, groups.x, groups.y, groups.z);
  if (profiling_) timestamp(VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT);
  dispatch_names_.push_back(kernel.name());
  dispatch_labels_.push_back(label_);
  return *this;
}

Sequence& Sequence::copy(const Tensor& src, const Tensor& dst, VkDeviceSize bytes, VkDeviceSize src_offset,
                         VkDeviceSize dst_offset) {
  if (src_offset + bytes > src.bytes() || dst_offset + bytes > dst.bytes())
    throw Error("Sequence::copy: range outside a tensor");
  if (bytes == 0) return *this;
  begin_if_needed();
  order_after_previous({src.buffer()}, {dst.buffer()});
  VkBufferCopy region{src_offset, dst_offset, bytes};
  vkCmdCopyBuffer(cb_, src.buffer(), dst.buffer(), 1, &region);
  return *this;
}

Sequence& Sequence::fill(const Tensor& dst, uint32_t word, VkDeviceSize offset, VkDeviceSize bytes) {
  if (offset % 4 || (bytes != VK_WHOLE_SIZE && (bytes % 4 || offset + bytes > dst.bytes())) || offset > dst.bytes())
    throw Error("Sequence::fill: range outside the tensor or not a multiple of 4 bytes");
  if (bytes == 0 || offset == dst.bytes()) return *this;
  begin_if_needed();
  order_after_previous({}, {dst.buffer()});
  vkCmdFillBuffer(cb_, dst.buffer(), offset, bytes, word);
  return *this;
}

void Sequence::submit() {
  VkDevice device = context_.device().handle();
  if (!recording_) return;  // nothing recorded
  if (!ended_) {
    // Make every device write visible to the host once the fence signals.
    VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    barrier.srcAccessMask = kDeviceWrites;
    barrier.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    vkCmdPipelineBarrier(cb_, kDeviceStages, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &barrier, 0, nullptr, 0, nullptr);
    check_vk(vkEndCommandBuffer(cb_), "vkEndCommandBuffer");
    ended_ = true;
  }
  VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  submit.commandBufferCount = 1;
  submit.pCommandBuffers = &cb_;
  check_vk(vkResetFences(device, 1, &fence_), "vkResetFences");
  check_vk(vkQueueSubmit(context_.device().queue(), 1, &submit, fence_), "vkQueueSubmit");
  check_vk(vkWaitForFences(device, 1, &fence_, VK_TRUE, UINT64_MAX), "vkWaitForFences");
  if (profiling_) read_timestamps();
}

void Sequence::read_timestamps() {
  std::vector<uint64_t> ticks(queries_used_);
  for (std::size_t p = 0; p < query_pools_.size(); ++p) {
    uint32_t first = static_cast<uint32_t>(p) * kQueriesPerPool;
    uint32_t count = std::min(kQueriesPerPool, queries_used_ - first);
    check_vk(vkGetQueryPoolResults(context_.device().handle(), query_pools_[p], 0, count,
                                   count * sizeof(uint64_t), ticks.data() + first, sizeof(uint64_t),
                                   VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT),
             "vkGetQueryPoolResults");
  }
  double ns_per_tick = context_.device().info().timestamp_period_ns;
  times_.clear();
  for (std::size_t d = 0; d < dispatch_names_.size(); ++d) {
    uint64_t t0 = ticks[2 * d], t1 = ticks[2 * d + 1];
    times_.push_back({dispatch_names_[d], dispatch_labels_[d], t1 >= t0 ? double(t1 - t0) * ns_per_tick * 1e-6 : 0.0});
  }
}

void Sequence::destroy_owned_objects() {
  VkDevice device = context_.device().handle();
  for (VkQueryPool pool : query_pools_) vkDestroyQueryPool(device, pool, nullptr);
  for (VkDescriptorPool pool : descriptor_pools_) vkDestroyDescriptorPool(device, pool, nullptr);
  for (VkBufferView view : buffer_views_) vkDestroyBufferView(device, view, nullptr);
  query_pools_.clear();
  descriptor_pools_.clear();
  buffer_views_.clear();
}

std::vector<KernelTime> Sequence::kernel_times() const {
  std::map<std::string, KernelTime> by_name;
  for (const DispatchTime& t : times_) {
    KernelTime& k = by_name[t.kernel];
    k.kernel = t.kernel;
    ++k.dispatches;
    k.total_ms += t.ms;
  }
  std::vector<KernelTime> result;
  for (auto& [name, k] : by_name) result.push_back(k);
  std::sort(result.begin(), result.end(), [](auto& a, auto& b) { return a.total_ms > b.total_ms; });
  return result;
}

void Sequence::reset() {
  if (recording_ && !ended_) vkEndCommandBuffer(cb_);
  check_vk(vkResetCommandBuffer(cb_, 0), "vkResetCommandBuffer");
  destroy_owned_objects();
  queries_used_ = 0;
  dispatch_names_.clear();
  dispatch_labels_.clear();
  label_.clear();
  times_.clear();
  written_.clear();
  read_.clear();
  barriers_ = 0;
  recording_ = ended_ = false;
}

}  // namespace vkm
