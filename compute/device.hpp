#pragma once
// Physical-device discovery and ranking, and the logical device with its
// compute queue, command pool and on-disk pipeline cache.
#include <vulkan/vulkan.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace vkm {

class Instance;

enum class DeviceKind { discrete_gpu, integrated_gpu, virtual_gpu, cpu, other };

const char* device_kind_name(DeviceKind kind);

struct DeviceInfo {
  uint32_t index = 0;
  std::string name;
  DeviceKind kind = DeviceKind::other;
  std::string driver_name;  // e.g. "llvmpipe", "NVIDIA"
  std::string driver_info;
  uint32_t api_version = 0;
  uint32_t vendor_id = 0;
  uint32_t device_id = 0;
  std::array<uint8_t, VK_UUID_SIZE> cache_uuid{};
  std::array<uint8_t, VK_UUID_SIZE> device_uuid{};  // NVIDIA's equals CUDA's GPU UUID (nvidia-smi -L)
  std::optional<uint32_t> compute_queue_family;
  bool timestamps = false;  // the compute queue has valid timestamp bits
  float timestamp_period_ns = 0;
  uint32_t subgroup_size = 0;
  bool subgroup_shuffle = false;  // GL_KHR_shader_subgroup_shuffle in compute shaders
  uint64_t max_storage_buffer_range = 0;
  uint32_t max_push_constants_size = 0;
  uint32_t max_workgroup_invocations = 0;
  std::array<uint32_t, 3> max_workgroup_size{};
  std::array<uint32_t, 3> max_workgroup_count{};
  uint32_t max_shared_memory = 0;
  uint64_t min_storage_buffer_offset_alignment = 0;
  uint32_t max_texel_buffer_elements = 0;
  uint64_t min_texel_buffer_offset_alignment = 0;
  uint64_t device_local_bytes = 0;
  bool unified_memory = false;  // some memory type is both device-local and host-visible

  // Higher is preferred: discrete > integrated > virtual > CPU; -1 = unusable.
  int rank() const;
  // Subgroup shuffles in subgroups of 4 to 64 lanes, a multiple of 4: what the
  // kernels need that make a workgroup one subgroup and share values by
  // shuffles (GEMM bcast and quads, conv_c4, gemv).
  bool runs_shuffle_kernels() const;
};

std::vector<DeviceInfo> list_devices(const Instance& instance);

// Picks a device: `requested` (an index into list_devices), else the
// VKMOCAP_DEVICE environment variable, else the GPU a scheduler granted
// (granted_gpu), else the best-ranked one.
std::size_t choose_device(const std::vector<DeviceInfo>& devices, std::optional<std::size_t> requested);

// The GPU that CUDA_VISIBLE_DEVICES (NVIDIA) or ROCR_VISIBLE_DEVICES (AMD)
// grant this process, as Slurm sets them for a job's --gres=gpu and
// Kubernetes' device plugins do: the first entry, as a GPU UUID
// ("GPU-5a3f...", matched exactly against the Vulkan device UUID) or as an
// index k (the vendor's k-th Vulkan device in enumeration order, which the
// Linux loader sorts by PCI bus, as nvidia-smi numbers them). Set but empty,
// "-1" or "NoDevFiles": no GPU was granted, so the best CPU device. Nothing
// when neither variable is set or nothing matches; `why` says which rule chose.
std::optional<std::size_t> granted_gpu(const std::vector<DeviceInfo>& devices, std::string* why = nullptr);

std::filesystem::path pipeline_cache_directory();

class Device {
 public:
  Device(const Instance& instance, std::optional<std::size_t> requested = std::nullopt);
  ~Device();
  Device(const Device&) = delete;
  Device& operator=(const Device&) = delete;

  const DeviceInfo& info() const { return info_; }
  bool is_cpu() const { return info_.kind == DeviceKind::cpu; }
  VkPhysicalDevice physical() const { return physical_; }
  VkDevice handle() const { return device_; }
  VkQueue queue() const { return queue_; }
  uint32_t queue_family() const { return *info_.compute_queue_family; }
  VkCommandPool command_pool() const { return command_pool_; }
  VkPipelineCache pipeline_cache() const { return pipeline_cache_; }
  const VkPhysicalDeviceMemoryProperties& memory_properties() const { return memory_; }

  // Pipelines this device has compiled (every Kernel::pipeline miss), and the
  // time vkCreateComputePipelines took for them: what a cold start costs.
  struct PipelineStats {
    int created = 0;
    double milliseconds = 0;
  };
  PipelineStats pipeline_stats() const;
  // Counts one, and with VKMOCAP_PIPELINE_LOG=FILE appends "kernel constants..."
  // to FILE (how tests check that `vkmocap warmup` built what a run needs).
  void record_pipeline_creation(const std::string& kernel, const std::vector<uint32_t>& constants,
                                double milliseconds) const;

  // Writes the pipeline cache to disk now (also done on destruction).
  void save_pipeline_cache() const;
  std::filesystem::path pipeline_cache_file() const;

  // Records commands with `record` into a one-time command buffer and waits.
  template <class F>
  void run_now(F&& record) const;

 private:
  VkCommandBuffer begin_one_time() const;
  void end_one_time(VkCommandBuffer cb) const;
  void create_pipeline_cache();

  DeviceInfo info_;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  VkCommandPool command_pool_ = VK_NULL_HANDLE;
  VkPipelineCache pipeline_cache_ = VK_NULL_HANDLE;
  VkPhysicalDeviceMemoryProperties memory_{};
  mutable std::atomic<int> pipelines_created_{0};
  mutable std::atomic<int64_t> pipeline_nanoseconds_{0};
  mutable std::mutex pipeline_log_mutex_;
};

template <class F>
void Device::run_now(F&& record) const {
  VkCommandBuffer cb = begin_one_time();
  record(cb);
  end_one_time(cb);
}

}  // namespace vkm
