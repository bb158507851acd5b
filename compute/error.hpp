#pragma once
// Errors raised by the compute runtime. Every Vulkan call goes through
// check_vk so that a failure names the call and the VkResult, never crashes.
#include <vulkan/vulkan.h>

#include <stdexcept>
#include <string>

namespace vkm {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class VulkanError : public Error {
 public:
  VulkanError(VkResult result, const std::string& what);
  VkResult result() const { return result_; }

 private:
  VkResult result_;
};

const char* vk_result_name(VkResult result);

inline void check_vk(VkResult result, const char* call) {
  if (result != VK_SUCCESS) throw VulkanError(result, call);
}

}  // namespace vkm
