#include "compute/instance.hpp"

#include <atomic>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>

#include "compute/error.hpp"

namespace vkm {

std::atomic<std::size_t> total_validation_messages{0};

std::size_t validation_message_count() { return total_validation_messages.load(); }

namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

bool layer_available(const char* name) {
  uint32_t count = 0;
  vkEnumerateInstanceLayerProperties(&count, nullptr);
  std::vector<VkLayerProperties> layers(count);
  vkEnumerateInstanceLayerProperties(&count, layers.data());
  for (const auto& layer : layers)
    if (std::strcmp(layer.layerName, name) == 0) return true;
  return false;
}

bool extension_available(const char* name) {
  uint32_t count = 0;
  vkEnumerateInstanceExtensionProperties(nullptr, &count, nullptr);
  std::vector<VkExtensionProperties> extensions(count);
  vkEnumerateInstanceExtensionProperties(nullptr, &count, extensions.data());
  for (const auto& e : extensions)
    if (std::strcmp(e.extensionName, name) == 0) return true;
  return false;
}

}  // namespace

InstanceOptions InstanceOptions::from_environment() {
  InstanceOptions options;
  if (const char* v = std::getenv("VKMOCAP_VALIDATION")) {
    std::string value = v;
    options.validation = value == "1" || value == "require";
    options.require_validation = value == "require";
  }
  return options;
}

void prefer_wide_lavapipe_vectors() {
#if defined(__x86_64__) || defined(__i386__)
  // llvmpipe compiles shaders for 256-bit vectors (8 lanes) unless told
  // otherwise; on CPUs with AVX-512 the 16-lane build runs ResNet-50 about
  // 20% faster (bench/README.md) and the other networks as fast. It reads the
  // variable when the driver loads, so it is set before any Vulkan call, and
  // only when the user has not chosen.
  if (!std::getenv("LP_NATIVE_VECTOR_WIDTH") && __builtin_cpu_supports("avx512f"))
    setenv("LP_NATIVE_VECTOR_WIDTH", "512", 0);
#endif
}

void create_driver_cache_folder() {
  // Mesa creates only the last folder of MESA_SHADER_CACHE_DIR and otherwise
  // runs without its cache, silently recompiling every shader (25 s of the
  // first detection on lavapipe); a cache put on fresh scratch space
  // (a cluster node, a container) is usually deeper than that.
  const char* dir = std::getenv("MESA_SHADER_CACHE_DIR");
  if (!dir || !*dir) return;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
}

Instance::Instance(const InstanceOptions& options) {
  prefer_wide_lavapipe_vectors();
  create_driver_cache_folder();
  bool validation = options.validation || options.require_validation;
  if (validation && !layer_available(kValidationLayer)) {
    if (options.require_validation)
      throw Error(std::string(kValidationLayer) +
                  " was requested but is not installed (Debian package vulkan-validationlayers)");
    validation = false;
  }
  validation = validation && extension_available(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);

  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "vkmocap";
  app.applicationVersion = VK_MAKE_VERSION(0, 1, 0);
  app.pEngineName = "vkmocap";
  app.apiVersion = VK_API_VERSION_1_1;

  std::vector<const char*> layers;
  std::vector<const char*> extensions;
  if (validation) {
    layers.push_back(kValidationLayer);
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  }

  VkDebugUtilsMessengerCreateInfoEXT messenger_info{
      VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
  messenger_info.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                                   VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  messenger_info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                               VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                               VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  messenger_info.pfnUserCallback = &Instance::on_message;
  messenger_info.pUserData = this;

  VkInstanceCreateInfo info{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  info.pApplicationInfo = &app;
  info.enabledLayerCount = static_cast<uint32_t>(layers.size());
  info.ppEnabledLayerNames = layers.data();
  info.enabledExtensionCount = static_cast<uint32_t>(extensions.size());
  info.ppEnabledExtensionNames = extensions.data();
  if (validation) info.pNext = &messenger_info;  // also catches messages of vkCreateInstance

  VkResult result = vkCreateInstance(&info, nullptr, &instance_);
  if (result == VK_ERROR_INCOMPATIBLE_DRIVER || result == VK_ERROR_INITIALIZATION_FAILED)
    throw VulkanError(result,
                      "no Vulkan driver could be loaded (vkCreateInstance). Install "
                      "mesa-vulkan-drivers for the CPU fallback (lavapipe), or check "
                      "VK_ICD_FILENAMES / VK_DRIVER_FILES");
  check_vk(result, "vkCreateInstance");

  if (validation) {
    auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
    if (create) check_vk(create(instance_, &messenger_info, nullptr, &messenger_),
                         "vkCreateDebugUtilsMessengerEXT");
  }
}

Instance::~Instance() {
  if (messenger_ != VK_NULL_HANDLE) {
    auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
    if (destroy) destroy(instance_, messenger_, nullptr);
  }
  if (instance_ != VK_NULL_HANDLE) vkDestroyInstance(instance_, nullptr);
  if (!messages_.empty() && std::getenv("VKMOCAP_VALIDATION"))
    std::cerr << "vkmocap: " << messages_.size() << " Vulkan validation message(s)\n";
}

VKAPI_ATTR VkBool32 VKAPI_CALL Instance::on_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                    VkDebugUtilsMessageTypeFlagsEXT,
                                                    const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                    void* user) {
  auto* self = static_cast<Instance*>(user);
  std::string text = (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) ? "error: " : "warning: ";
  text += data && data->pMessage ? data->pMessage : "(no text)";
  std::cerr << "[vulkan validation] " << text << "\n";
  std::lock_guard lock(self->mutex_);
  self->messages_.push_back(std::move(text));
  total_validation_messages.fetch_add(1);
  return VK_FALSE;
}

std::size_t Instance::validation_message_count() const {
  std::lock_guard lock(mutex_);
  return messages_.size();
}

std::vector<std::string> Instance::validation_messages() const {
  std::lock_guard lock(mutex_);
  return messages_;
}

void Instance::clear_validation_messages() {
  std::lock_guard lock(mutex_);
  messages_.clear();
}

}  // namespace vkm
