#pragma once
// A compute pipeline built from one embedded SPIR-V module (shaders/<name>.comp), with its
// descriptor set layout (storage buffers at bindings 0..n-1), push-constant range and the one
// descriptor set it is dispatched with.
#include <cstdint>
#include <span>
#include <string>

#include "host/vk/buffer.hpp"

namespace dualmap::vk {

class ComputePipeline {
 public:
  /// Builds the pipeline of shader `name` (entry point "main") with `storage_buffers`
  /// bindings (at least as many as the shader declares; passes of one submission share them) and `push_bytes` of push constants (a multiple of 4, at most the device's
  /// maxPushConstantsSize). `variant` is the value of the shader's specialisation constant 0
  /// (`layout(constant_id = 0)`, DUALMAP_VARIANT in shaders/shared.h; ignored by a shader
  /// without one): the driver folds the branches on it at pipeline creation, so a pipeline
  /// holds only its variant's code. Throws dualmap::Error("vulkan", ...) for an unknown shader
  /// or a size the device does not support.
  ComputePipeline(const Device& device, const std::string& name, uint32_t storage_buffers,
                  uint32_t push_bytes, uint32_t variant = 0);
  ~ComputePipeline();
  ComputePipeline(const ComputePipeline&) = delete;
  ComputePipeline& operator=(const ComputePipeline&) = delete;

  const std::string& name() const { return name_; }
  uint32_t storage_buffers() const { return storage_buffers_; }
  uint32_t push_bytes() const { return push_bytes_; }
  uint32_t variant() const { return variant_; }

  /// Points binding k of the descriptor set at buffers[k] (whole buffer). The set must not be
  /// in use by a pending command buffer (dispatches here wait for their fence).
  void bind(std::span<const Buffer* const> buffers);

  /// Records bind pipeline + descriptor set + push constants + vkCmdDispatch(x, y, 1).
  void record(VkCommandBuffer cmd, const void* push, uint32_t groups_x, uint32_t groups_y) const;

 private:
  VkDevice device_;
  std::string name_;
  uint32_t storage_buffers_;
  uint32_t push_bytes_;
  uint32_t variant_;
  VkDescriptorSetLayout set_layout_ = VK_NULL_HANDLE;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
  VkDescriptorPool pool_ = VK_NULL_HANDLE;
  VkDescriptorSet set_ = VK_NULL_HANDLE;
  void release() noexcept;
};

}  // namespace dualmap::vk
