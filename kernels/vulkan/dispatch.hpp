#pragma once
// The one way a kernel runs on Vulkan: copy its inputs into the context's storage buffers,
// dispatch the GLSL twin over n items (workgroups of DUALMAP_WORKGROUP_SIZE), copy the outputs
// back. Timestamp queries around the dispatch give the kernel-only time.
//
// Shader convention (shaders/shared.h): storage buffers at bindings 0..k-1 in the order of the
// Binding list, the push-constant struct given here, and the item index from
// DUALMAP_ITEM_INDEX() checked against an item count the shader reads from its push constants
// (the dispatch rounds n up to whole workgroups and may use a 2D grid of groups).
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace dualmap::vulkan {

enum class Access { In, Out, InOut };

/// One storage buffer: host memory of `bytes` bytes copied to the device (In), from it (Out)
/// or both (InOut).
struct Binding {
  void* data;
  size_t bytes;
  Access access;
};

template <class T>
Binding input(const std::vector<T>& v) {
  return {const_cast<T*>(v.data()), v.size() * sizeof(T), Access::In};
}
template <class T>
Binding output(std::vector<T>& v) {
  return {v.data(), v.size() * sizeof(T), Access::Out};
}
template <class T>
Binding in_out(std::vector<T>& v) {
  return {v.data(), v.size() * sizeof(T), Access::InOut};
}

struct DispatchTiming {
  double kernel_ms = 0;  ///< device time between the timestamps around the dispatch (NaN: none)
  double total_ms = 0;   ///< host time: upload + record + submit + wait + download
};

/// Runs shader `shader` (shaders/<shader>.comp) over `n_items` items, its pipeline
/// specialised to `variant` (DUALMAP_VARIANT of shaders/shared.h). Throws
/// dualmap::Error("vulkan", ...) when there is no device, the shader is unknown, n_items
/// exceeds the device's grid, or a Vulkan call fails. n_items == 0 does nothing.
DispatchTiming dispatch(const char* shader, std::span<const Binding> buffers, const void* push,
                        size_t push_size, size_t n_items, uint32_t variant = 0);

/// One dispatch of a multi-pass submission.
struct Pass {
  const char* shader;
  const void* push;
  size_t push_size;
  size_t n_items;  ///< 0: the pass is skipped
  uint32_t variant = 0;  ///< the pipeline's DUALMAP_VARIANT (see dispatch())
};

/// Runs `passes` in order in one submission over the same buffers (every pass sees bindings
/// 0..k-1; a pass reads what earlier passes wrote). Uploads before the first pass, downloads
/// after the last; kernel_ms spans all passes. Errors as dispatch().
DispatchTiming dispatch_passes(std::span<const Pass> passes, std::span<const Binding> buffers);

/// Running totals of every dispatch of this process, for benchmarks (take the difference
/// of two readings).
struct KernelClock {
  double kernel_ms = 0;
  double total_ms = 0;
  uint64_t dispatches = 0;
};
KernelClock kernel_clock();

}  // namespace dualmap::vulkan
