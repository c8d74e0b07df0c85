#if DUALMAP_HAVE_VULKAN
#include "host/vk/pipeline.hpp"

#include <algorithm>
#include <vector>

#include "host/core/error.hpp"
#include "shaders/spirv.hpp"

namespace dualmap::vk {
namespace {

/// Number of descriptor bindings the module declares (the highest Binding decoration + 1),
/// read from its OpDecorate instructions (SPIR-V spec 2.3: header of 5 words, then
/// instructions whose first word is word_count << 16 | opcode).
uint32_t declared_bindings(const SpirvModule& m) {
  constexpr uint32_t kOpDecorate = 71, kDecorationBinding = 33;
  uint32_t count = 0;
  for (size_t at = 5; at < m.count;) {
    const uint32_t words = m.words[at] >> 16, opcode = m.words[at] & 0xffffu;
    if (words == 0 || at + words > m.count) break;
    if (opcode == kOpDecorate && words >= 4 && m.words[at + 2] == kDecorationBinding)
      count = std::max(count, m.words[at + 3] + 1);
    at += words;
  }
  return count;
}

}  // namespace

ComputePipeline::ComputePipeline(const Device& device, const std::string& name,
                                 uint32_t storage_buffers, uint32_t push_bytes, uint32_t variant)
    : device_(device.handle()), name_(name), storage_buffers_(storage_buffers),
      push_bytes_(push_bytes), variant_(variant) {
  const SpirvModule spirv = spirv_module(name.c_str());
  if (!spirv.words)
    throw Error("vulkan", "no embedded shader '" + name + "' (shaders/" + name + ".comp)");
  if (declared_bindings(spirv) > storage_buffers)
    throw Error("vulkan", "shader '" + name + "' declares " +
                              std::to_string(declared_bindings(spirv)) + " buffer bindings, only " +
                              std::to_string(storage_buffers) + " were given");
  if (push_bytes % 4 != 0 || push_bytes > device.properties().limits.maxPushConstantsSize)
    throw Error("vulkan", "shader '" + name + "': " + std::to_string(push_bytes) +
                              " bytes of push constants (the device allows " +
                              std::to_string(device.properties().limits.maxPushConstantsSize) +
                              ", in multiples of 4)");
  VkShaderModule module = VK_NULL_HANDLE;
  try {
    std::vector<VkDescriptorSetLayoutBinding> bindings(storage_buffers);
    for (uint32_t k = 0; k < storage_buffers; ++k) {
      bindings[k].binding = k;
      bindings[k].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
      bindings[k].descriptorCount = 1;
      bindings[k].stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
    }
    VkDescriptorSetLayoutCreateInfo dsl{};
    dsl.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO;
    dsl.bindingCount = storage_buffers;
    dsl.pBindings = bindings.data();
    check(vkCreateDescriptorSetLayout(device_, &dsl, nullptr, &set_layout_),
          "vkCreateDescriptorSetLayout");

    VkPushConstantRange range{VK_SHADER_STAGE_COMPUTE_BIT, 0, push_bytes};
    VkPipelineLayoutCreateInfo plci{};
    plci.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO;
    plci.setLayoutCount = 1;
    plci.pSetLayouts = &set_layout_;
    plci.pushConstantRangeCount = push_bytes > 0 ? 1 : 0;
    plci.pPushConstantRanges = &range;
    check(vkCreatePipelineLayout(device_, &plci, nullptr, &layout_), "vkCreatePipelineLayout");

    VkShaderModuleCreateInfo smci{};
    smci.sType = VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO;
    smci.codeSize = spirv.count * 4;
    smci.pCode = spirv.words;
    check(vkCreateShaderModule(device_, &smci, nullptr, &module), "vkCreateShaderModule");
    VkComputePipelineCreateInfo cpci{};
    cpci.sType = VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO;
    cpci.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
    cpci.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    cpci.stage.module = module;
    cpci.stage.pName = "main";
    const VkSpecializationMapEntry variant_entry{0, 0, sizeof(uint32_t)};  // constant_id 0
    VkSpecializationInfo specialization{};
    specialization.mapEntryCount = 1;
    specialization.pMapEntries = &variant_entry;
    specialization.dataSize = sizeof variant_;
    specialization.pData = &variant_;
    cpci.stage.pSpecializationInfo = &specialization;
    cpci.layout = layout_;
    check(vkCreateComputePipelines(device_, VK_NULL_HANDLE, 1, &cpci, nullptr, &pipeline_),
          ("vkCreateComputePipelines(" + name + ")").c_str());
    vkDestroyShaderModule(device_, module, nullptr);  // the pipeline keeps what it needs
    module = VK_NULL_HANDLE;

    if (storage_buffers > 0) {
      VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, storage_buffers};
      VkDescriptorPoolCreateInfo dpci{};
      dpci.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO;
      dpci.maxSets = 1;
      dpci.poolSizeCount = 1;
      dpci.pPoolSizes = &size;
      check(vkCreateDescriptorPool(device_, &dpci, nullptr, &pool_), "vkCreateDescriptorPool");
      VkDescriptorSetAllocateInfo dsai{};
      dsai.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO;
      dsai.descriptorPool = pool_;
      dsai.descriptorSetCount = 1;
      dsai.pSetLayouts = &set_layout_;
      check(vkAllocateDescriptorSets(device_, &dsai, &set_), "vkAllocateDescriptorSets");
    }
  } catch (...) {
    if (module != VK_NULL_HANDLE) vkDestroyShaderModule(device_, module, nullptr);
    release();
    throw;
  }
}

ComputePipeline::~ComputePipeline() { release(); }

void ComputePipeline::release() noexcept {
  if (pool_ != VK_NULL_HANDLE) vkDestroyDescriptorPool(device_, pool_, nullptr);  // frees set_
  if (pipeline_ != VK_NULL_HANDLE) vkDestroyPipeline(device_, pipeline_, nullptr);
  if (layout_ != VK_NULL_HANDLE) vkDestroyPipelineLayout(device_, layout_, nullptr);
  if (set_layout_ != VK_NULL_HANDLE) vkDestroyDescriptorSetLayout(device_, set_layout_, nullptr);
  pool_ = VK_NULL_HANDLE;
  pipeline_ = VK_NULL_HANDLE;
  layout_ = VK_NULL_HANDLE;
  set_layout_ = VK_NULL_HANDLE;
}

void ComputePipeline::bind(std::span<const Buffer* const> buffers) {
  if (buffers.size() != storage_buffers_)
    throw Error("vulkan", "shader '" + name_ + "' takes " + std::to_string(storage_buffers_) +
                              " buffers, got " + std::to_string(buffers.size()));
  std::vector<VkDescriptorBufferInfo> infos(buffers.size());
  std::vector<VkWriteDescriptorSet> writes(buffers.size());
  for (size_t k = 0; k < buffers.size(); ++k) {
    infos[k] = {buffers[k]->handle(), 0, VK_WHOLE_SIZE};
    writes[k].sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
    writes[k].dstSet = set_;
    writes[k].dstBinding = static_cast<uint32_t>(k);
    writes[k].descriptorCount = 1;
    writes[k].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    writes[k].pBufferInfo = &infos[k];
  }
  if (!writes.empty())
    vkUpdateDescriptorSets(device_, static_cast<uint32_t>(writes.size()), writes.data(), 0, nullptr);
}

void ComputePipeline::record(VkCommandBuffer cmd, const void* push, uint32_t groups_x,
                             uint32_t groups_y) const {
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_);
  if (set_ != VK_NULL_HANDLE)
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout_, 0, 1, &set_, 0, nullptr);
  if (push_bytes_ > 0)
    vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_COMPUTE_BIT, 0, push_bytes_, push);
  vkCmdDispatch(cmd, groups_x, groups_y, 1);
}

}  // namespace dualmap::vk
#endif  // DUALMAP_HAVE_VULKAN
