#pragma once
// The entry point of the runtime (Kompute's Manager): instance, chosen
// device, memory pool and the kernels built from the embedded shaders.
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "compute/device.hpp"
#include "compute/instance.hpp"
#include "compute/kernel.hpp"
#include "compute/memory_pool.hpp"

namespace vkm {

struct ContextOptions {
  std::optional<std::size_t> device;  // index into list_devices(); default: VKMOCAP_DEVICE or best
  InstanceOptions instance = InstanceOptions::from_environment();
  bool profile = false;  // timestamp every dispatch (also VKMOCAP_PROFILE=1)
};

class Context {
 public:
  explicit Context(const ContextOptions& options = {});
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  Instance& instance() { return *instance_; }
  const Device& device() const { return *device_; }
  MemoryPool& memory() { return *memory_; }
  bool profiling() const { return profile_; }

  // The kernel compiled from shaders/<name>.comp, created on first use.
  Kernel& kernel(std::string_view name);

 private:
  std::unique_ptr<Instance> instance_;
  std::unique_ptr<Device> device_;
  std::unique_ptr<MemoryPool> memory_;
  std::map<std::string, std::unique_ptr<Kernel>, std::less<>> kernels_;
  bool profile_ = false;
};

}  // namespace vkm
