#pragma once
// The process-wide Vulkan context: one device, its pipelines (built on first use, one per
// shader), reusable storage buffers, one command buffer and a timestamp pool. Created lazily
// by context() on the first Vulkan dispatch and reused by every later call and scan.
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "host/vk/buffer.hpp"
#include "host/vk/commands.hpp"
#include "host/vk/device.hpp"
#include "host/vk/pipeline.hpp"
#include "host/vk/timestamps.hpp"

namespace dualmap::vk {

class Context {
 public:
  Context();  ///< throws dualmap::Error("vulkan", ...) when there is no device

  /// The cached pipeline of `shader` with that many bindings and push bytes, specialised to
  /// `variant` (ComputePipeline), built on first use. Throws dualmap::Error("vulkan", ...) when
  /// the shader is unknown or declares more bindings.
  ComputePipeline& pipeline(const std::string& shader, uint32_t storage_buffers,
                            uint32_t push_bytes, uint32_t variant = 0);
  /// Storage buffer number `slot`, holding at least `bytes`: reused while big enough, replaced
  /// by a bigger one otherwise (buffers persist until release_buffers()).
  Buffer& slot(size_t slot, size_t bytes);
  /// Frees the cached storage buffers (the next dispatch allocates again).
  void release_buffers();
  /// Bytes held by the cached storage buffers.
  size_t buffer_bytes() const;

  // Declaration order is destruction order in reverse: the device outlives everything.
  Device device;
  CommandBuffer commands{device};
  TimestampPool timestamps{device, 2};
  /// Serialises dispatches: one command buffer, one descriptor set per pipeline.
  std::mutex mutex;

 private:
  // By shader / bindings / push bytes / variant.
  std::map<std::string, std::unique_ptr<ComputePipeline>> pipelines_;
  std::vector<std::unique_ptr<Buffer>> slots_;  // stable addresses while slots are added
};

/// The process-wide context, created on first call. Throws dualmap::Error("vulkan", ...)
/// (the same message on every call) when no Vulkan loader or device is present.
Context& context();

}  // namespace dualmap::vk
