#if DUALMAP_HAVE_VULKAN
#include "host/vk/context.hpp"

#include "host/core/error.hpp"
#include "host/vk/available.hpp"

namespace dualmap::vk {

Context::Context() = default;

ComputePipeline& Context::pipeline(const std::string& shader, uint32_t storage_buffers,
                                   uint32_t push_bytes, uint32_t variant) {
  const std::string key = shader + "/" + std::to_string(storage_buffers) + "/" +
                          std::to_string(push_bytes) + "/" + std::to_string(variant);
  auto it = pipelines_.find(key);
  if (it == pipelines_.end())
    it = pipelines_
             .emplace(key, std::make_unique<ComputePipeline>(device, shader, storage_buffers,
                                                             push_bytes, variant))
             .first;
  return *it->second;
}

Buffer& Context::slot(size_t slot, size_t bytes) {
  if (slot >= slots_.size()) slots_.resize(slot + 1);
  if (!slots_[slot] || slots_[slot]->size() < bytes)
    slots_[slot] = std::make_unique<Buffer>(device, bytes);
  return *slots_[slot];
}

void Context::release_buffers() { slots_.clear(); }

size_t Context::buffer_bytes() const {
  size_t total = 0;
  for (const auto& b : slots_) total += b ? b->size() : 0;
  return total;
}

namespace {
struct Shared {
  std::mutex mutex;
  std::unique_ptr<Context> context;
  std::string failure;  // set once creation failed: later calls fail the same way, fast
};
Shared& shared() {
  static Shared s;
  return s;
}
}  // namespace

Context& context() {
  Shared& s = shared();
  std::lock_guard<std::mutex> lock(s.mutex);
  if (s.context) return *s.context;
  if (!s.failure.empty()) throw Error("vulkan", s.failure);
  try {
    s.context = std::make_unique<Context>();
  } catch (const Error& e) {
    s.failure = e.problem();
    throw;
  }
  return *s.context;
}

}  // namespace dualmap::vk

namespace dualmap {

bool vulkan_available() { return vulkan_unavailable_reason().empty(); }

std::string vulkan_unavailable_reason() {
  try {
    vk::context();
    return {};
  } catch (const Error& e) {
    return e.what();
  }
}

std::string vulkan_status() {
  try {
    const vk::Device& d = vk::context().device;
    return d.name() + " (" + d.type_name() + ")";
  } catch (const Error& e) {
    return e.what();
  }
}

}  // namespace dualmap
#else  // !DUALMAP_HAVE_VULKAN
#include <string>

#include "host/vk/available.hpp"

namespace dualmap {
bool vulkan_available() { return false; }
std::string vulkan_unavailable_reason() {
  return "vulkan: dualmap was built without Vulkan (DUALMAP_WITH_VULKAN=OFF)";
}
std::string vulkan_status() { return vulkan_unavailable_reason(); }
}  // namespace dualmap
#endif  // DUALMAP_HAVE_VULKAN
