#pragma once
// One task per item (a segment, a row, a fan) on exec's CPU back-end, handed out dynamically:
// one loop per thread of exec, each taking the next item from a shared counter until none is
// left. Items differ in size by orders of magnitude (office: 1953 primary segments, the four
// largest 77 % of the points, all among the first ids), and a static split of the index range
// (TBB's auto partitioner cuts it into a few chunks per thread, OpenMP's static schedule into
// one) gave one thread the large ones in a row; from a counter a thread takes the next item as
// soon as it is free. Each item runs exactly once, whichever thread takes it, so items that
// write only their own outputs give the same result on every back-end and thread count.
#include <algorithm>
#include <atomic>
#include <cstddef>

#include "kernels/backend.hpp"

namespace dualmap::przybylski {

/// The index space per loop: every chunk the back-ends cut (at most 1024 indices, TBB or OpenMP)
/// holds the first index of at most one loop, so each loop can run on a thread of its own.
inline constexpr size_t kTaskSpread = 1024;

/// Calls f(t) for every t in [0, count) on exec's back-end, each t once, items taken in
/// ascending order from a shared counter by one loop per thread.
template <class F>
void parallel_for_tasks(const Exec& exec, size_t count, F&& f) {
  if (count == 0) return;
  const size_t loops = std::min(count, static_cast<size_t>(std::max(thread_count(exec), 1)));
  if (loops == 1) {
    for (size_t t = 0; t < count; ++t) f(t);
    return;
  }
  std::atomic<size_t> next{0};
  parallel_for_chunks(exec, loops * kTaskSpread, [&](size_t b, size_t e) {
    for (size_t l = (b + kTaskSpread - 1) / kTaskSpread; l * kTaskSpread < e; ++l)
      for (size_t t = next.fetch_add(1, std::memory_order_relaxed); t < count;
           t = next.fetch_add(1, std::memory_order_relaxed))
        f(t);
  });
}

}  // namespace dualmap::przybylski
