#pragma once
// A Sequence records many dispatches and copies into one command buffer and
// runs them with one submit. Barriers are derived from what each command
// reads and writes (read-after-write, write-after-read, write-after-write):
// callers never place them. With profiling on, every dispatch is timestamped.
#include <vulkan/vulkan.h>

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <set>
#include <span>
#include <string>
#include <vector>

namespace vkm {

class Context;
class Kernel;
class Tensor;
struct DeviceInfo;

enum class Access { read, write, read_write };

// One binding: a tensor (or a byte range of it) and how the kernel uses it.
// A kernel's `samplerBuffer` bindings read the tensor as texels of
// texel_components floats (1 or 4): on lavapipe a texel fetch is one vector
// gather, where a storage-buffer load is a loop over the lanes.
struct Binding {
  const Tensor* tensor = nullptr;
  Access access = Access::read;
  VkDeviceSize offset = 0;
  VkDeviceSize range = VK_WHOLE_SIZE;
  uint32_t texel_components = 1;
};
inline Binding in(const Tensor& t, VkDeviceSize offset = 0, VkDeviceSize range = VK_WHOLE_SIZE) {
  return {&t, Access::read, offset, range};
}
inline Binding out(const Tensor& t, VkDeviceSize offset = 0, VkDeviceSize range = VK_WHOLE_SIZE) {
  return {&t, Access::write, offset, range};
}
inline Binding inout(const Tensor& t, VkDeviceSize offset = 0, VkDeviceSize range = VK_WHOLE_SIZE) {
  return {&t, Access::read_write, offset, range};
}

inline Binding texels(const Tensor& t, uint32_t components = 1, VkDeviceSize offset = 0,
                      VkDeviceSize range = VK_WHOLE_SIZE) {
  return {&t, Access::read, offset, range, components};
}

struct Groups {
  uint32_t x = 1, y = 1, z = 1;
};

// Enough workgroups of `workgroup_size` invocations for `invocations`, in x
// and then in y once x reaches the device's limit; kernels find their index as
// gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x + gl_GlobalInvocationID.x.
Groups spread_groups(const DeviceInfo& device, uint64_t invocations, uint32_t workgroup_size = 64);

struct DispatchTime {
  std::string kernel;
  std::string label;  // what the caller was recording (set_label), e.g. a layer name
  double ms = 0;
};

struct KernelTime {
  std::string kernel;
  int dispatches = 0;
  double total_ms = 0;
};

class Sequence {
 public:
  explicit Sequence(Context& context);
  ~Sequence();
  Sequence(const Sequence&) = delete;
  Sequence& operator=(const Sequence&) = delete;

  Sequence& dispatch(Kernel& kernel, std::span<const Binding> bindings, std::span<const std::byte> push,
                     Groups groups, std::span<const uint32_t> specialization = {});

  template <class Push>
  Sequence& dispatch(Kernel& kernel, std::initializer_list<Binding> bindings, const Push& push, Groups groups,
                     std::initializer_list<uint32_t> specialization = {}) {
    static_assert(sizeof(Push) <= 128, "push constants are limited to 128 bytes");
    return dispatch(kernel, std::span<const Binding>(bindings.begin(), bindings.size()),
                    std::as_bytes(std::span<const Push>(&push, 1)), groups,
                    std::span<const uint32_t>(specialization.begin(), specialization.size()));
  }

  Sequence& copy(const Tensor& src, const Tensor& dst, VkDeviceSize bytes, VkDeviceSize src_offset = 0,
                 VkDeviceSize dst_offset = 0);
  // Fills bytes [offset, offset + bytes) of dst (multiples of 4; all of it by default) with word.
  Sequence& fill(const Tensor& dst, uint32_t word = 0, VkDeviceSize offset = 0, VkDeviceSize bytes = VK_WHOLE_SIZE);

  // Names the dispatches recorded from now on in the timings (e.g. a layer name).
  void set_label(std::string label) { label_ = std::move(label); }

  // Runs what was recorded and waits. May be called again to re-run.
  void submit();
  // Forgets everything recorded so that a new sequence can be recorded.
  void reset();

  std::size_t dispatch_count() const { return dispatch_names_.size(); }
  std::size_t barrier_count() const { return barriers_; }
  bool profiling() const { return profiling_; }
  // Per dispatch and per kernel name, from the last submit (profiling only).
  const std::vector<DispatchTime>& dispatch_times() const { return times_; }
  std::vector<KernelTime> kernel_times() const;

 private:
  void begin_if_needed();
  void order_after_previous(const std::vector<VkBuffer>& reads, const std::vector<VkBuffer>& writes);
  VkDescriptorSet allocate_set(VkDescriptorSetLayout layout);
  VkBufferView texel_view(const Kernel& kernel, std::size_t b, const Binding& binding, VkDeviceSize range);
  void destroy_owned_objects();
  void timestamp(VkPipelineStageFlagBits stage);
  void read_timestamps();

  Context& context_;
  VkCommandBuffer cb_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
  bool recording_ = false;
  bool ended_ = false;
  std::vector<VkDescriptorPool> descriptor_pools_;
  std::vector<VkBufferView> buffer_views_;  // of texel-buffer bindings, alive until reset
  // Buffers accessed since the last barrier.
  std::set<VkBuffer> written_, read_;
  std::size_t barriers_ = 0;
  // Profiling.
  bool profiling_ = false;
  std::vector<VkQueryPool> query_pools_;
  uint32_t queries_used_ = 0;
  std::vector<std::string> dispatch_names_, dispatch_labels_;
  std::string label_;
  std::vector<DispatchTime> times_;
};

}  // namespace vkm
