// `vkmocap devices`: lists the Vulkan devices, the one that would be chosen,
// and the limits that matter to the kernels.
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>

#include "compute/device.hpp"
#include "compute/instance.hpp"
#include "host/cli/commands.hpp"
#include "host/cli/context_options.hpp"
#include "host/cli/driver_shader_cache.hpp"

namespace vkm::cli {
namespace {

std::string version_text(uint32_t v) {
  return std::to_string(VK_API_VERSION_MAJOR(v)) + "." + std::to_string(VK_API_VERSION_MINOR(v)) + "." +
         std::to_string(VK_API_VERSION_PATCH(v));
}

void print_device(const DeviceInfo& d, bool chosen) {
  std::cout << (chosen ? "* " : "  ") << "[" << d.index << "] " << d.name << " (" << device_kind_name(d.kind)
            << ")\n";
  std::cout << "      driver: " << (d.driver_name.empty() ? "?" : d.driver_name)
            << (d.driver_info.empty() ? "" : " " + d.driver_info) << ", Vulkan " << version_text(d.api_version)
            << "\n";
  if (!d.compute_queue_family) {
    std::cout << "      no compute queue: unusable\n";
    return;
  }
  std::cout << "      memory: " << (d.device_local_bytes >> 20) << " MiB device-local"
            << (d.unified_memory ? ", unified with the host (no staging)" : ", staged transfers") << "\n";
  std::cout << "      maxStorageBufferRange: " << d.max_storage_buffer_range << " bytes ("
            << (d.max_storage_buffer_range >> 20) << " MiB)\n";
  std::cout << "      workgroup: max " << d.max_workgroup_invocations << " invocations, size "
            << d.max_workgroup_size[0] << "x" << d.max_workgroup_size[1] << "x" << d.max_workgroup_size[2]
            << ", shared memory " << d.max_shared_memory << " bytes, subgroup " << d.subgroup_size << "\n";
  // As CUDA_VISIBLE_DEVICES and nvidia-smi -L write it (NVIDIA's Vulkan and CUDA UUIDs agree).
  std::ostringstream uuid;
  uuid << std::hex << std::setfill('0');
  for (std::size_t i = 0; i < d.device_uuid.size(); ++i)
    uuid << (i == 4 || i == 6 || i == 8 || i == 10 ? "-" : "") << std::setw(2) << int(d.device_uuid[i]);
  std::cout << "      UUID: " << uuid.str()
            << (d.kind == DeviceKind::cpu ? "" : " (CUDA_VISIBLE_DEVICES=GPU-" + uuid.str() + " picks it)") << "\n";
  std::cout << "      push constants: " << d.max_push_constants_size << " bytes; timestamps: "
            << (d.timestamps ? "yes (" + std::to_string(d.timestamp_period_ns) + " ns/tick)" : std::string("no"))
            << "\n";
}

}  // namespace

Command add_devices_command(CLI::App& app, const GlobalOptions& global) {
  CLI::App* sub = app.add_subcommand("devices", "list Vulkan devices and the one vkmocap would use");
  return {sub, [&global]() {
    ContextOptions options = context_options(global);
    Instance instance(options.instance);
    std::vector<DeviceInfo> devices = list_devices(instance);
    std::size_t chosen = choose_device(devices, options.device);
    std::cout << devices.size() << " Vulkan device(s); * = chosen (--device N or VKMOCAP_DEVICE to pick)\n";
    for (const DeviceInfo& d : devices) print_device(d, d.index == chosen);
    std::string why;
    const std::optional<std::size_t> granted = granted_gpu(devices, &why);
    if (!why.empty() && !options.device && !std::getenv("VKMOCAP_DEVICE"))
      std::cout << why << (granted ? "" : "; so the best-ranked device") << "\n";
    std::cout << "pipeline cache: " << pipeline_cache_directory().string()
              << " (VKMOCAP_CACHE_DIR moves it; vkmocap warmup fills it)\n";
    if (const std::string driver_cache = driver_shader_cache(devices[chosen]).description; !driver_cache.empty())
      std::cout << "driver shader cache: " << driver_cache << "\n";
    return int(kOk);
  }};
}

}  // namespace vkm::cli
