#include "kernels/vulkan/dispatch.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <mutex>

#include "host/core/error.hpp"
#include "host/vk/context.hpp"
#include "shaders/shared.h"

namespace dualmap::vulkan {
namespace {

std::mutex g_clock_mutex;
KernelClock g_clock;

/// Workgroups for n items: x up to the device limit, the rest over y.
void group_grid(const vk::Device& device, const char* shader, size_t n_items, uint32_t& gx,
                uint32_t& gy) {
  const size_t wg = DUALMAP_WORKGROUP_SIZE;
  const size_t groups = (n_items + wg - 1) / wg;
  const uint32_t* max_groups = device.properties().limits.maxComputeWorkGroupCount;
  const size_t x = std::min<size_t>(groups, max_groups[0]);
  const size_t y = (groups + x - 1) / x;
  if (y > max_groups[1] || n_items > UINT32_MAX)
    throw Error("vulkan", std::string(shader) + ": " + std::to_string(n_items) +
                              " items exceed the device's dispatch grid");
  gx = static_cast<uint32_t>(x);
  gy = static_cast<uint32_t>(y);
}

}  // namespace

DispatchTiming dispatch(const char* shader, std::span<const Binding> buffers, const void* push,
                        size_t push_size, size_t n_items, uint32_t variant) {
  const Pass pass{shader, push, push_size, n_items, variant};
  return dispatch_passes(std::span<const Pass>(&pass, 1), buffers);
}

DispatchTiming dispatch_passes(std::span<const Pass> passes, std::span<const Binding> buffers) {
  using clock = std::chrono::steady_clock;
  vk::Context& ctx = vk::context();
  size_t work = 0;
  for (const Pass& p : passes) work += p.n_items;
  if (work == 0) return {};
  const auto start = clock::now();
  std::lock_guard<std::mutex> lock(ctx.mutex);

  const size_t max_range = ctx.device.properties().limits.maxStorageBufferRange;
  for (size_t k = 0; k < buffers.size(); ++k)
    if (buffers[k].bytes > max_range)
      throw Error("vulkan", std::string(passes.front().shader) + ": buffer " + std::to_string(k) +
                                " needs " + std::to_string(buffers[k].bytes) + " bytes, over " +
                                ctx.device.name() + "'s maxStorageBufferRange of " +
                                std::to_string(max_range) + " (use a CPU back-end)");
  std::vector<const vk::Buffer*> bound(buffers.size());
  for (size_t k = 0; k < buffers.size(); ++k) {
    vk::Buffer& b = ctx.slot(k, buffers[k].bytes);
    if (buffers[k].access != Access::Out && buffers[k].bytes > 0)
      std::memcpy(b.data(), buffers[k].data, buffers[k].bytes);
    bound[k] = &b;
  }

  const VkCommandBuffer cmd = ctx.commands.handle();
  ctx.commands.begin();
  ctx.timestamps.reset(cmd);
  ctx.timestamps.write(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, 0);
  bool first = true;
  for (const Pass& p : passes) {
    if (p.n_items == 0) continue;
    uint32_t gx = 0, gy = 0;
    group_grid(ctx.device, p.shader, p.n_items, gx, gy);
    vk::ComputePipeline& pipeline = ctx.pipeline(p.shader, static_cast<uint32_t>(buffers.size()),
                                                 static_cast<uint32_t>(p.push_size), p.variant);
    pipeline.bind(bound);
    if (!first) {
      VkMemoryBarrier between{};
      between.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER;
      between.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
      between.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT;
      // This pass reads (and may overwrite) what the previous pass wrote.
      vk::vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                               VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 1, &between, 0, nullptr,
                               0, nullptr);
    }
    pipeline.record(cmd, p.push, gx, gy);
    first = false;
  }
  ctx.timestamps.write(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, 1);
  VkMemoryBarrier to_host{};
  to_host.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER;
  to_host.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
  to_host.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
  // Shader writes must be available to host reads of the mapped buffers after the fence.
  vk::vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_HOST_BIT,
                           0, 1, &to_host, 0, nullptr, 0, nullptr);
  ctx.commands.submit_and_wait();

  for (size_t k = 0; k < buffers.size(); ++k)
    if (buffers[k].access != Access::In && buffers[k].bytes > 0)
      std::memcpy(buffers[k].data, bound[k]->data(), buffers[k].bytes);

  DispatchTiming t;
  t.kernel_ms = ctx.timestamps.elapsed_ms(0, 1);
  t.total_ms = std::chrono::duration<double, std::milli>(clock::now() - start).count();
  {
    std::lock_guard<std::mutex> clock_lock(g_clock_mutex);
    g_clock.kernel_ms += t.kernel_ms;
    g_clock.total_ms += t.total_ms;
    ++g_clock.dispatches;
  }
  return t;
}

KernelClock kernel_clock() {
  std::lock_guard<std::mutex> lock(g_clock_mutex);
  return g_clock;
}

}  // namespace dualmap::vulkan
