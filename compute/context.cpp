#include "compute/context.hpp"

#include <cstdlib>

#include "compute/error.hpp"
#include "compute/shader_library.hpp"

namespace vkm {

Context::Context(const ContextOptions& options)
    : instance_(std::make_unique<Instance>(options.instance)),
      device_(std::make_unique<Device>(*instance_, options.device)),
      memory_(std::make_unique<MemoryPool>(*device_)) {
  const char* env = std::getenv("VKMOCAP_PROFILE");
  profile_ = options.profile || (env && std::string_view(env) == "1");
  profile_ = profile_ && device_->info().timestamps;
}

Context::~Context() {
  kernels_.clear();  // pipelines go before the device
}

Kernel& Context::kernel(std::string_view name) {
  if (auto it = kernels_.find(name); it != kernels_.end()) return *it->second;
  const auto& library = shaders::registry();
  auto code = library.find(name);
  if (code == library.end()) throw Error("no embedded shader named '" + std::string(name) + "'");
  auto kernel = std::make_unique<Kernel>(*device_, std::string(name), code->second);
  return *kernels_.emplace(std::string(name), std::move(kernel)).first->second;
}

}  // namespace vkm
