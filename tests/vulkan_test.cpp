#include "tests/vulkan_test.hpp"

#include <cstdlib>

namespace vkm::test {

Context& shared_context() {
  static std::unique_ptr<Context> context = [] {
    ContextOptions options;
    const char* v = std::getenv("VKMOCAP_VALIDATION");
    options.instance.validation = true;
    options.instance.require_validation = v && std::string(v) == "require";
    options.profile = true;
    return std::make_unique<Context>(options);
  }();
  return *context;
}

}  // namespace vkm::test
