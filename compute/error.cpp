#include "compute/error.hpp"

namespace vkm {

VulkanError::VulkanError(VkResult result, const std::string& what)
    : Error(what + " failed: " + vk_result_name(result)), result_(result) {}

const char* vk_result_name(VkResult result) {
  switch (result) {
#define VKM_CASE(x) \
  case x:           \
    return #x;
    VKM_CASE(VK_SUCCESS)
    VKM_CASE(VK_NOT_READY)
    VKM_CASE(VK_TIMEOUT)
    VKM_CASE(VK_INCOMPLETE)
    VKM_CASE(VK_ERROR_OUT_OF_HOST_MEMORY)
    VKM_CASE(VK_ERROR_OUT_OF_DEVICE_MEMORY)
    VKM_CASE(VK_ERROR_INITIALIZATION_FAILED)
    VKM_CASE(VK_ERROR_DEVICE_LOST)
    VKM_CASE(VK_ERROR_MEMORY_MAP_FAILED)
    VKM_CASE(VK_ERROR_LAYER_NOT_PRESENT)
    VKM_CASE(VK_ERROR_EXTENSION_NOT_PRESENT)
    VKM_CASE(VK_ERROR_FEATURE_NOT_PRESENT)
    VKM_CASE(VK_ERROR_INCOMPATIBLE_DRIVER)
    VKM_CASE(VK_ERROR_TOO_MANY_OBJECTS)
    VKM_CASE(VK_ERROR_FORMAT_NOT_SUPPORTED)
    VKM_CASE(VK_ERROR_FRAGMENTED_POOL)
    VKM_CASE(VK_ERROR_OUT_OF_POOL_MEMORY)
    VKM_CASE(VK_ERROR_INVALID_SHADER_NV)
#undef VKM_CASE
    default:
      return "VK_ERROR_UNKNOWN";
  }
}

}  // namespace vkm
