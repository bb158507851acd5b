#pragma once
// The Vulkan instance, optionally with the Khronos validation layer. Every
// validation message (warning or error) is kept, so tests can fail on any.
#include <vulkan/vulkan.h>

#include <mutex>
#include <string>
#include <vector>

namespace vkm {

struct InstanceOptions {
  // Enable VK_LAYER_KHRONOS_validation. Default: the VKMOCAP_VALIDATION
  // environment variable ("1" enables, "require" enables and fails when the
  // layer is missing).
  bool validation = false;
  bool require_validation = false;
  static InstanceOptions from_environment();
};

// Validation messages received by every Instance of this process so far
// (the CLI fails with them when VKMOCAP_VALIDATION=require).
std::size_t validation_message_count();

// Asks lavapipe for 512-bit (16-lane) shaders on CPUs with AVX-512 unless
// LP_NATIVE_VECTOR_WIDTH is set; called by Instance before the driver loads.
void prefer_wide_lavapipe_vectors();

// Creates the folder MESA_SHADER_CACHE_DIR names (with its parents) when it is
// set and missing; called by Instance before the driver loads.
void create_driver_cache_folder();

class Instance {
 public:
  explicit Instance(const InstanceOptions& options = InstanceOptions::from_environment());
  ~Instance();
  Instance(const Instance&) = delete;
  Instance& operator=(const Instance&) = delete;

  VkInstance handle() const { return instance_; }
  bool validation_enabled() const { return messenger_ != VK_NULL_HANDLE; }
  std::size_t validation_message_count() const;
  std::vector<std::string> validation_messages() const;
  void clear_validation_messages();

 private:
  static VKAPI_ATTR VkBool32 VKAPI_CALL on_message(
      VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT type,
      const VkDebugUtilsMessengerCallbackDataEXT* data, void* user);

  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  mutable std::mutex mutex_;
  std::vector<std::string> messages_;
};

}  // namespace vkm
