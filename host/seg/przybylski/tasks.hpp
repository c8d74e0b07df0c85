#pragma once
// One task per item (a segment) on exec's CPU back-end, through parallel_for_chunks: the index
// space is spread so that every chunk the back-ends cut (at most 1024 indices, TBB or OpenMP)
// holds the first index of at most a few items, and each item runs exactly once, in the chunk
// holding index item * kTaskSpread. Items must write only their own outputs.
#include <cstddef>

#include "kernels/backend.hpp"

namespace dualmap::przybylski {

inline constexpr size_t kTaskSpread = 1024;

/// Calls f(t) for every t in [0, count) on exec's back-end, each t once.
template <class F>
void parallel_for_tasks(const Exec& exec, size_t count, F&& f) {
  parallel_for_chunks(exec, count * kTaskSpread, [&](size_t b, size_t e) {
    for (size_t t = (b + kTaskSpread - 1) / kTaskSpread; t * kTaskSpread < e; ++t) f(t);
  });
}

}  // namespace dualmap::przybylski
