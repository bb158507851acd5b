#include "compute/device.hpp"

#include <cstdlib>
#include <cctype>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

#include "compute/error.hpp"
#include "compute/instance.hpp"

namespace vkm {
namespace {

DeviceKind kind_of(VkPhysicalDeviceType type) {
  switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return DeviceKind::discrete_gpu;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return DeviceKind::integrated_gpu;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return DeviceKind::virtual_gpu;
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return DeviceKind::cpu;
    default: return DeviceKind::other;
  }
}

DeviceInfo describe(VkPhysicalDevice physical, uint32_t index) {
  DeviceInfo info;
  info.index = index;

  VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
  VkPhysicalDeviceSubgroupProperties subgroup{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES};
  VkPhysicalDeviceProperties basic{};
  vkGetPhysicalDeviceProperties(physical, &basic);
  VkPhysicalDeviceIDProperties ids{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_ID_PROPERTIES};
  subgroup.pNext = basic.apiVersion >= VK_API_VERSION_1_2 ? static_cast<void*>(&driver) : nullptr;
  driver.pNext = &ids;
  if (!subgroup.pNext) subgroup.pNext = &ids;
  VkPhysicalDeviceProperties2 props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
  props.pNext = &subgroup;
  vkGetPhysicalDeviceProperties2(physical, &props);
  const VkPhysicalDeviceLimits& limits = props.properties.limits;

  info.name = props.properties.deviceName;
  info.kind = kind_of(props.properties.deviceType);
  info.api_version = props.properties.apiVersion;
  info.vendor_id = props.properties.vendorID;
  info.device_id = props.properties.deviceID;
  std::memcpy(info.cache_uuid.data(), props.properties.pipelineCacheUUID, VK_UUID_SIZE);
  std::memcpy(info.device_uuid.data(), ids.deviceUUID, VK_UUID_SIZE);
  if (basic.apiVersion >= VK_API_VERSION_1_2) {
    info.driver_name = driver.driverName;
    info.driver_info = driver.driverInfo;
  }
  info.subgroup_size = subgroup.subgroupSize;
  info.subgroup_shuffle = (subgroup.supportedStages & VK_SHADER_STAGE_COMPUTE_BIT) &&
                          (subgroup.supportedOperations & VK_SUBGROUP_FEATURE_SHUFFLE_BIT);
  info.max_storage_buffer_range = limits.maxStorageBufferRange;
  info.max_push_constants_size = limits.maxPushConstantsSize;
  info.max_workgroup_invocations = limits.maxComputeWorkGroupInvocations;
  for (int i = 0; i < 3; ++i) {
    info.max_workgroup_size[i] = limits.maxComputeWorkGroupSize[i];
    info.max_workgroup_count[i] = limits.maxComputeWorkGroupCount[i];
  }
  info.max_shared_memory = limits.maxComputeSharedMemorySize;
  info.min_storage_buffer_offset_alignment = limits.minStorageBufferOffsetAlignment;
  info.max_texel_buffer_elements = limits.maxTexelBufferElements;
  info.min_texel_buffer_offset_alignment = limits.minTexelBufferOffsetAlignment;
  info.timestamp_period_ns = limits.timestampPeriod;

  uint32_t families = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(physical, &families, nullptr);
  std::vector<VkQueueFamilyProperties> family_props(families);
  vkGetPhysicalDeviceQueueFamilyProperties(physical, &families, family_props.data());
  // Prefer a family with compute and graphics (it is the fast universal queue
  // on most GPUs and the only one on lavapipe); else any compute family.
  for (int pass = 0; pass < 2 && !info.compute_queue_family; ++pass) {
    for (uint32_t f = 0; f < families; ++f) {
      VkQueueFlags flags = family_props[f].queueFlags;
      bool ok = (flags & VK_QUEUE_COMPUTE_BIT) && (pass == 1 || (flags & VK_QUEUE_GRAPHICS_BIT));
      if (ok && family_props[f].queueCount > 0) {
        info.compute_queue_family = f;
        info.timestamps = family_props[f].timestampValidBits > 0 && limits.timestampPeriod > 0;
        break;
      }
    }
  }

  VkPhysicalDeviceMemoryProperties memory{};
  vkGetPhysicalDeviceMemoryProperties(physical, &memory);
  for (uint32_t h = 0; h < memory.memoryHeapCount; ++h)
    if (memory.memoryHeaps[h].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT)
      info.device_local_bytes += memory.memoryHeaps[h].size;
  for (uint32_t t = 0; t < memory.memoryTypeCount; ++t) {
    VkMemoryPropertyFlags f = memory.memoryTypes[t].propertyFlags;
    if ((f & VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT) && (f & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT) &&
        (f & VK_MEMORY_PROPERTY_HOST_COHERENT_BIT) &&
        memory.memoryHeaps[memory.memoryTypes[t].heapIndex].size >= info.device_local_bytes / 2)
      info.unified_memory = true;  // a small BAR window on a discrete GPU does not count
  }
  return info;
}

std::string hex(const uint8_t* bytes, std::size_t n) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  for (std::size_t i = 0; i < n; ++i) {
    s += digits[bytes[i] >> 4];
    s += digits[bytes[i] & 15];
  }
  return s;
}

}  // namespace

const char* device_kind_name(DeviceKind kind) {
  switch (kind) {
    case DeviceKind::discrete_gpu: return "discrete GPU";
    case DeviceKind::integrated_gpu: return "integrated GPU";
    case DeviceKind::virtual_gpu: return "virtual GPU";
    case DeviceKind::cpu: return "CPU";
    default: return "other";
  }
}

bool DeviceInfo::runs_shuffle_kernels() const {
  return subgroup_shuffle && subgroup_size >= 4 && subgroup_size <= 64 && subgroup_size % 4 == 0;
}

int DeviceInfo::rank() const {
  if (!compute_queue_family) return -1;
  switch (kind) {
    case DeviceKind::discrete_gpu: return 4;
    case DeviceKind::integrated_gpu: return 3;
    case DeviceKind::virtual_gpu: return 2;
    case DeviceKind::cpu: return 1;
    default: return 0;
  }
}

std::vector<DeviceInfo> list_devices(const Instance& instance) {
  uint32_t count = 0;
  check_vk(vkEnumeratePhysicalDevices(instance.handle(), &count, nullptr), "vkEnumeratePhysicalDevices");
  std::vector<VkPhysicalDevice> physical(count);
  check_vk(vkEnumeratePhysicalDevices(instance.handle(), &count, physical.data()),
           "vkEnumeratePhysicalDevices");
  std::vector<DeviceInfo> devices;
  for (uint32_t i = 0; i < count; ++i) devices.push_back(describe(physical[i], i));
  return devices;
}

std::optional<std::size_t> granted_gpu(const std::vector<DeviceInfo>& devices, std::string* why) {
  struct Grant {
    const char* variable;
    uint32_t vendor;
  };
  for (const Grant& grant : {Grant{"CUDA_VISIBLE_DEVICES", 0x10de}, Grant{"ROCR_VISIBLE_DEVICES", 0x1002}}) {
    const char* value = std::getenv(grant.variable);
    if (!value) continue;
    std::string first = value;
    first = first.substr(0, first.find(','));
    first.erase(0, first.find_first_not_of(' '));
    first.erase(first.find_last_not_of(' ') + 1);
    const std::string told = std::string(grant.variable) + "=" + value;
    if (first.empty() || first == "-1" || first == "NoDevFiles") {
      std::optional<std::size_t> cpu;
      for (std::size_t i = 0; i < devices.size(); ++i)
        if (devices[i].kind == DeviceKind::cpu && devices[i].compute_queue_family) cpu = cpu ? cpu : i;
      if (why) *why = told + ": no GPU granted, so the CPU";
      if (cpu) return cpu;
      continue;
    }
    if (first.rfind("GPU-", 0) == 0) {
      std::string wanted;
      for (char c : first.substr(4))
        if (c != '-') wanted += char(std::tolower(static_cast<unsigned char>(c)));
      for (std::size_t i = 0; i < devices.size(); ++i)
        if (hex(devices[i].device_uuid.data(), VK_UUID_SIZE) == wanted) {
          if (why) *why = told + ": the GPU with that UUID";
          return i;
        }
      if (why) *why = told + ": no Vulkan device has that UUID";
      continue;
    }
    char* end = nullptr;
    const unsigned long k = std::strtoul(first.c_str(), &end, 10);
    if (end == first.c_str() || *end != '\0') {
      if (why) *why = told + ": neither an index nor a GPU UUID";
      continue;
    }
    unsigned long seen = 0;
    for (std::size_t i = 0; i < devices.size(); ++i)
      if (devices[i].vendor_id == grant.vendor && devices[i].kind != DeviceKind::cpu && seen++ == k) {
        if (why) *why = told + ": GPU " + std::to_string(k) + " of that vendor";
        return i;
      }
    if (why) *why = told + ": the vendor has no GPU " + std::to_string(k) + " here";
  }
  return std::nullopt;
}

std::size_t choose_device(const std::vector<DeviceInfo>& devices, std::optional<std::size_t> requested) {
  if (devices.empty())
    throw Error(
        "no Vulkan device found. Install mesa-vulkan-drivers for the CPU fallback (lavapipe), or "
        "check VK_ICD_FILENAMES / VK_DRIVER_FILES");
  if (!requested) {
    if (const char* env = std::getenv("VKMOCAP_DEVICE")) {
      char* end = nullptr;
      unsigned long v = std::strtoul(env, &end, 10);
      if (end == env || *end != '\0')
        throw Error(std::string("VKMOCAP_DEVICE must be a device index, got '") + env + "'");
      requested = v;
    }
  }
  if (requested) {
    if (*requested >= devices.size())
      throw Error("device " + std::to_string(*requested) + " does not exist (" +
                  std::to_string(devices.size()) + " Vulkan device(s); see `vkmocap devices`)");
    if (!devices[*requested].compute_queue_family)
      throw Error("device " + std::to_string(*requested) + " (" + devices[*requested].name +
                  ") has no compute queue");
    return *requested;
  }
  if (const std::optional<std::size_t> granted = granted_gpu(devices))
    if (devices[*granted].compute_queue_family) return *granted;
  std::size_t best = 0;
  for (std::size_t i = 1; i < devices.size(); ++i)
    if (devices[i].rank() > devices[best].rank()) best = i;
  if (devices[best].rank() < 0) throw Error("no Vulkan device has a compute queue");
  return best;
}

std::filesystem::path pipeline_cache_directory() {
  if (const char* dir = std::getenv("VKMOCAP_CACHE_DIR")) return dir;
  if (const char* xdg = std::getenv("XDG_CACHE_HOME")) return std::filesystem::path(xdg) / "vkmocap";
  if (const char* home = std::getenv("HOME")) return std::filesystem::path(home) / ".cache" / "vkmocap";
  return std::filesystem::temp_directory_path() / "vkmocap-cache";
}

Device::Device(const Instance& instance, std::optional<std::size_t> requested) {
  std::vector<DeviceInfo> devices = list_devices(instance);
  std::size_t chosen = choose_device(devices, requested);
  info_ = devices[chosen];
  uint32_t count = 0;
  vkEnumeratePhysicalDevices(instance.handle(), &count, nullptr);
  std::vector<VkPhysicalDevice> physical(count);
  vkEnumeratePhysicalDevices(instance.handle(), &count, physical.data());
  physical_ = physical[chosen];
  vkGetPhysicalDeviceMemoryProperties(physical_, &memory_);

  float priority = 1.0f;
  VkDeviceQueueCreateInfo queue_info{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  queue_info.queueFamilyIndex = queue_family();
  queue_info.queueCount = 1;
  queue_info.pQueuePriorities = &priority;
  VkDeviceCreateInfo device_info{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
  device_info.queueCreateInfoCount = 1;
  device_info.pQueueCreateInfos = &queue_info;
  check_vk(vkCreateDevice(physical_, &device_info, nullptr, &device_), "vkCreateDevice");
  vkGetDeviceQueue(device_, queue_family(), 0, &queue_);

  VkCommandPoolCreateInfo pool_info{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  pool_info.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  pool_info.queueFamilyIndex = queue_family();
  check_vk(vkCreateCommandPool(device_, &pool_info, nullptr, &command_pool_), "vkCreateCommandPool");
  create_pipeline_cache();
}

Device::~Device() {
  if (device_ == VK_NULL_HANDLE) return;
  vkDeviceWaitIdle(device_);
  try {
    save_pipeline_cache();
  } catch (...) {
    // A cache that cannot be written only costs start-up time next run.
  }
  vkDestroyPipelineCache(device_, pipeline_cache_, nullptr);
  vkDestroyCommandPool(device_, command_pool_, nullptr);
  vkDestroyDevice(device_, nullptr);
}

Device::PipelineStats Device::pipeline_stats() const {
  return {pipelines_created_.load(), double(pipeline_nanoseconds_.load()) * 1e-6};
}

void Device::record_pipeline_creation(const std::string& kernel, const std::vector<uint32_t>& constants,
                                      double milliseconds) const {
  pipelines_created_ += 1;
  pipeline_nanoseconds_ += int64_t(milliseconds * 1e6);
  const char* log = std::getenv("VKMOCAP_PIPELINE_LOG");
  if (!log || !*log) return;
  std::ostringstream line;
  line << kernel;
  for (uint32_t c : constants) line << " " << c;
  line << "\n";
  std::lock_guard lock(pipeline_log_mutex_);
  std::ofstream(log, std::ios::app) << line.str();
}

std::filesystem::path Device::pipeline_cache_file() const {
  std::ostringstream name;
  name << "pipelines-" << std::hex << info_.vendor_id << "-" << info_.device_id << "-"
       << hex(info_.cache_uuid.data(), VK_UUID_SIZE) << ".bin";
  return pipeline_cache_directory() / name.str();
}

void Device::create_pipeline_cache() {
  std::vector<char> data;
  std::ifstream in(pipeline_cache_file(), std::ios::binary);
  if (in) data.assign(std::istreambuf_iterator<char>(in), {});
  // Only hand the driver a cache whose header matches this device; anything
  // else (truncated, another GPU, another driver build) is ignored.
  bool valid = data.size() >= 32;
  if (valid) {
    uint32_t header[4];
    std::memcpy(header, data.data(), sizeof header);
    valid = header[0] >= 32 && header[1] == VK_PIPELINE_CACHE_HEADER_VERSION_ONE &&
            header[2] == info_.vendor_id && header[3] == info_.device_id &&
            std::memcmp(data.data() + 16, info_.cache_uuid.data(), VK_UUID_SIZE) == 0;
  }
  VkPipelineCacheCreateInfo cache_info{VK_STRUCTURE_TYPE_PIPELINE_CACHE_CREATE_INFO};
  if (valid) {
    cache_info.initialDataSize = data.size();
    cache_info.pInitialData = data.data();
  }
  check_vk(vkCreatePipelineCache(device_, &cache_info, nullptr, &pipeline_cache_), "vkCreatePipelineCache");
}

void Device::save_pipeline_cache() const {
  if (std::getenv("VKMOCAP_NO_PIPELINE_CACHE")) return;
  size_t size = 0;
  check_vk(vkGetPipelineCacheData(device_, pipeline_cache_, &size, nullptr), "vkGetPipelineCacheData");
  std::vector<char> data(size);
  check_vk(vkGetPipelineCacheData(device_, pipeline_cache_, &size, data.data()), "vkGetPipelineCacheData");
  std::filesystem::path file = pipeline_cache_file();
  std::error_code ec;
  std::filesystem::create_directories(file.parent_path(), ec);
  // Write to a temporary name and rename, so concurrent runs never read half a file.
  std::filesystem::path tmp = file;
  tmp += ".tmp" + std::to_string(reinterpret_cast<uintptr_t>(this));
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) return;
    out.write(data.data(), static_cast<std::streamsize>(size));
  }
  std::filesystem::rename(tmp, file, ec);
}

VkCommandBuffer Device::begin_one_time() const {
  VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  alloc.commandPool = command_pool_;
  alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  alloc.commandBufferCount = 1;
  VkCommandBuffer cb = VK_NULL_HANDLE;
  check_vk(vkAllocateCommandBuffers(device_, &alloc, &cb), "vkAllocateCommandBuffers");
  VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  check_vk(vkBeginCommandBuffer(cb, &begin), "vkBeginCommandBuffer");
  return cb;
}

void Device::end_one_time(VkCommandBuffer cb) const {
  check_vk(vkEndCommandBuffer(cb), "vkEndCommandBuffer");
  VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  submit.commandBufferCount = 1;
  submit.pCommandBuffers = &cb;
  VkResult r = vkQueueSubmit(queue_, 1, &submit, VK_NULL_HANDLE);
  if (r == VK_SUCCESS) r = vkQueueWaitIdle(queue_);
  vkFreeCommandBuffers(device_, command_pool_, 1, &cb);
  check_vk(r, "vkQueueSubmit (one-time commands)");
}

}  // namespace vkm
