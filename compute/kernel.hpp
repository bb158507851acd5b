#pragma once
// A compute kernel: one SPIR-V module, its descriptor-set layout (derived once
// from the module's bindings) and one pipeline per set of specialization
// constants, so the same shader serves GPUs and lavapipe with other tiles.
#include <vulkan/vulkan.h>

#include <cstdint>
#include <map>
#include <mutex>
#include <span>
#include <string>
#include <vector>

namespace vkm {

class Device;

// What a SPIR-V module declares: the bindings of set 0 (storage buffers, or
// uniform texel buffers for `samplerBuffer`s) and the specialization-constant
// ids it uses.
struct ShaderInterface {
  uint32_t binding_count = 0;
  std::vector<VkDescriptorType> binding_types;  // per binding
  std::vector<uint32_t> spec_ids;
};
ShaderInterface reflect_spirv(std::span<const uint32_t> words, const std::string& name);

class Kernel {
 public:
  // Push constants of every kernel fit in this many bytes (the minimum every
  // Vulkan device guarantees).
  static constexpr uint32_t kPushConstantBytes = 128;

  Kernel(const Device& device, std::string name, std::span<const uint32_t> spirv);
  ~Kernel();
  Kernel(const Kernel&) = delete;
  Kernel& operator=(const Kernel&) = delete;

  const std::string& name() const { return name_; }
  uint32_t binding_count() const { return interface_.binding_count; }
  VkDescriptorType binding_type(uint32_t binding) const { return interface_.binding_types[binding]; }
  VkPipelineLayout layout() const { return layout_; }
  VkDescriptorSetLayout set_layout() const { return set_layout_; }

  // specialization[i] is the value of constant_id = i.
  VkPipeline pipeline(std::span<const uint32_t> specialization);

 private:
  const Device& device_;
  std::string name_;
  ShaderInterface interface_;
  VkShaderModule module_ = VK_NULL_HANDLE;
  VkDescriptorSetLayout set_layout_ = VK_NULL_HANDLE;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  std::mutex mutex_;
  std::map<std::vector<uint32_t>, VkPipeline> pipelines_;
};

}  // namespace vkm
