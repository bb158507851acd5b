#include "compute/kernel.hpp"

#include <algorithm>
#include <chrono>
#include <set>

#include "compute/device.hpp"
#include "compute/error.hpp"

namespace vkm {
namespace {

constexpr uint32_t kSpirvMagic = 0x07230203;
constexpr uint32_t kOpDecorate = 71;
constexpr uint32_t kOpTypeImage = 25;
constexpr uint32_t kOpTypeSampledImage = 27;
constexpr uint32_t kOpTypePointer = 32;
constexpr uint32_t kOpVariable = 59;
constexpr uint32_t kDimBuffer = 5;
constexpr uint32_t kDecorationSpecId = 1;
constexpr uint32_t kDecorationBinding = 33;
constexpr uint32_t kDecorationDescriptorSet = 34;

}  // namespace

ShaderInterface reflect_spirv(std::span<const uint32_t> words, const std::string& name) {
  if (words.size() < 5 || words[0] != kSpirvMagic) throw Error("shader " + name + ": not a SPIR-V module");
  std::map<uint32_t, uint32_t> binding_of, set_of;  // id -> decoration value
  std::set<uint32_t> spec_ids;
  // Type ids that make a variable a uniform texel buffer: OpTypeImage of
  // Dim Buffer with Sampled = 1, the sampled image of it, a pointer to that.
  std::set<uint32_t> buffer_images, texel_buffer_types, texel_buffer_variables;
  std::map<uint32_t, uint32_t> pointee_of;
  for (std::size_t i = 5; i < words.size();) {
    uint32_t count = words[i] >> 16, opcode = words[i] & 0xffff;
    if (count == 0 || i + count > words.size()) throw Error("shader " + name + ": malformed SPIR-V");
    if (opcode == kOpDecorate && count >= 4) {
      uint32_t target = words[i + 1], decoration = words[i + 2], value = words[i + 3];
      if (decoration == kDecorationBinding) binding_of[target] = value;
      if (decoration == kDecorationDescriptorSet) set_of[target] = value;
      if (decoration == kDecorationSpecId) spec_ids.insert(value);
    }
    if (opcode == kOpTypeImage && count >= 9 && words[i + 3] == kDimBuffer && words[i + 7] == 1)
      buffer_images.insert(words[i + 1]);
    if (opcode == kOpTypeSampledImage && count >= 3 && buffer_images.count(words[i + 2]))
      texel_buffer_types.insert(words[i + 1]);
    if (opcode == kOpTypePointer && count >= 4) pointee_of[words[i + 1]] = words[i + 3];
    if (opcode == kOpVariable && count >= 4) {
      auto pointee = pointee_of.find(words[i + 1]);
      if (pointee != pointee_of.end() && texel_buffer_types.count(pointee->second))
        texel_buffer_variables.insert(words[i + 2]);
    }
    i += count;
  }
  ShaderInterface iface;
  for (auto [id, binding] : binding_of) {
    if (set_of.count(id) && set_of[id] != 0)
      throw Error("shader " + name + ": only descriptor set 0 is supported");
    iface.binding_count = std::max(iface.binding_count, binding + 1);
  }
  iface.binding_types.assign(iface.binding_count, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER);
  for (auto [id, binding] : binding_of)
    if (texel_buffer_variables.count(id)) iface.binding_types[binding] = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
  iface.spec_ids.assign(spec_ids.begin(), spec_ids.end());
  return iface;
}

Kernel::Kernel(const Device& device, std::string name, std::span<const uint32_t> spirv)
    : device_(device), name_(std::move(name)), interface_(reflect_spirv(spirv, name_)) {
  VkShaderModuleCreateInfo module_info{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  module_info.codeSize = spirv.size_bytes();
  module_info.pCode = spirv.data();
  check_vk(vkCreateShaderModule(device_.handle(), &module_info, nullptr, &module_), "vkCreateShaderModule");

  std::vector<VkDescriptorSetLayoutBinding> bindings(interface_.binding_count);
  for (uint32_t b = 0; b < interface_.binding_count; ++b) {
    bindings[b].binding = b;
    bindings[b].descriptorType = interface_.binding_types[b];
    bindings[b].descriptorCount = 1;
    bindings[b].stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
  }
  VkDescriptorSetLayoutCreateInfo set_info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  set_info.bindingCount = interface_.binding_count;
  set_info.pBindings = bindings.data();
  check_vk(vkCreateDescriptorSetLayout(device_.handle(), &set_info, nullptr, &set_layout_),
           "vkCreateDescriptorSetLayout");

  VkPushConstantRange push{VK_SHADER_STAGE_COMPUTE_BIT, 0, kPushConstantBytes};
  VkPipelineLayoutCreateInfo layout_info{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  layout_info.setLayoutCount = 1;
  layout_info.pSetLayouts = &set_layout_;
  layout_info.pushConstantRangeCount = 1;
  layout_info.pPushConstantRanges = &push;
  check_vk(vkCreatePipelineLayout(device_.handle(), &layout_info, nullptr, &layout_), "vkCreatePipelineLayout");
}

Kernel::~Kernel() {
  for (auto& [spec, pipeline] : pipelines_) vkDestroyPipeline(device_.handle(), pipeline, nullptr);
  vkDestroyPipelineLayout(device_.handle(), layout_, nullptr);
  vkDestroyDescriptorSetLayout(device_.handle(), set_layout_, nullptr);
  vkDestroyShaderModule(device_.handle(), module_, nullptr);
}

VkPipeline Kernel::pipeline(std::span<const uint32_t> specialization) {
  std::vector<uint32_t> key(specialization.begin(), specialization.end());
  std::lock_guard lock(mutex_);
  if (auto it = pipelines_.find(key); it != pipelines_.end()) return it->second;

  // Only constants the shader declares are passed on.
  std::vector<VkSpecializationMapEntry> entries;
  for (uint32_t id = 0; id < key.size(); ++id)
    if (std::binary_search(interface_.spec_ids.begin(), interface_.spec_ids.end(), id))
      entries.push_back({id, id * 4u, 4});
  VkSpecializationInfo spec_info{};
  spec_info.mapEntryCount = static_cast<uint32_t>(entries.size());
  spec_info.pMapEntries = entries.data();
  spec_info.dataSize = key.size() * 4;
  spec_info.pData = key.data();

  VkComputePipelineCreateInfo info{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
  info.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
  info.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  info.stage.module = module_;
  info.stage.pName = "main";
  info.stage.pSpecializationInfo = entries.empty() ? nullptr : &spec_info;
  info.layout = layout_;
  VkPipeline pipeline = VK_NULL_HANDLE;
  const auto start = std::chrono::steady_clock::now();
  check_vk(vkCreateComputePipelines(device_.handle(), device_.pipeline_cache(), 1, &info, nullptr, &pipeline),
           ("vkCreateComputePipelines (" + name_ + ")").c_str());
  device_.record_pipeline_creation(
      name_, key, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
  pipelines_.emplace(std::move(key), pipeline);
  return pipeline;
}

}  // namespace vkm
