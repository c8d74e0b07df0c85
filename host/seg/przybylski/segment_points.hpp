#pragma once
// The points of each segment as one array grouped by label (CSR), each segment's points in
// ascending index order: a per-segment loop over them visits the same points in the same order
// as a scan-wide loop filtered by label, so per-segment tasks give the same sums.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "host/seg/przybylski/tasks.hpp"
#include "kernels/backend.hpp"

namespace dualmap::przybylski {

struct SegmentPoints {
  std::vector<uint32_t> offset;  ///< segment k (1-based) holds index[offset[k-1] .. offset[k])
  std::vector<uint32_t> index;
  size_t size(int k) const { return offset[k] - offset[k - 1]; }
};

/// Groups the points i < n with label[i] in 1..count into g (others are left out), reusing g's
/// storage. Counting sort over fixed blocks of points on exec's back-end: each block counts its
/// labels, the blocks' starts follow in block order, then each block places its points in
/// index order; the result is that of one pass in index order, on any back-end.
inline void group_by_label(const Exec& exec, const int32_t* label, size_t n, int count,
                           SegmentPoints& g) {
  constexpr size_t kBlock = 16384;
  const size_t blocks = std::max<size_t>(1, (n + kBlock - 1) / kBlock);
  const size_t width = static_cast<size_t>(std::max(count, 0)) + 1;
  // start[b * width + k]: where block b's first point of segment k goes (after counting: its
  // count of segment k).
  static thread_local std::vector<uint32_t> start_buffer;
  std::vector<uint32_t>& start = start_buffer;  // the tasks use this thread's buffer
  start.assign(blocks * width, 0);
  // l - 1 < count as unsigned: 1 <= l <= count in one test (0 and negatives wrap past count).
  const uint32_t segments = static_cast<uint32_t>(width - 1);
  parallel_for_tasks(exec, blocks, [&](size_t b) {
    uint32_t* const c = &start[b * width];
    const size_t end = std::min(n, (b + 1) * kBlock);
    for (size_t i = b * kBlock; i < end; ++i) {
      const uint32_t l = static_cast<uint32_t>(label[i]);
      if (l - 1u < segments) ++c[l];
    }
  });
  // Segment k's points start after those of segments < k; within k, block b's after those of
  // blocks < b (rows of `start` walked in order, no strided pass).
  g.offset.assign(width, 0);
  for (size_t b = 0; b < blocks; ++b)
    for (size_t k = 1; k < width; ++k) g.offset[k] += start[b * width + k];
  for (size_t k = 1; k < width; ++k) g.offset[k] += g.offset[k - 1];
  const uint32_t total = g.offset[width - 1];
  static thread_local std::vector<uint32_t> next_buffer;
  std::vector<uint32_t>& next = next_buffer;
  next.assign(g.offset.begin(), g.offset.end());  // next[k]: segment k's first free place
  for (size_t b = 0; b < blocks; ++b)
    for (size_t k = 1; k < width; ++k) {
      const uint32_t c = start[b * width + k];
      start[b * width + k] = next[k - 1];
      next[k - 1] += c;
    }
  g.index.resize(total);
  uint32_t* const index = g.index.data();
  parallel_for_tasks(exec, blocks, [&](size_t b) {
    uint32_t* const fill = &start[b * width];
    const size_t end = std::min(n, (b + 1) * kBlock);
    for (size_t i = b * kBlock; i < end; ++i) {
      const uint32_t l = static_cast<uint32_t>(label[i]);
      if (l - 1u < segments) index[fill[l]++] = static_cast<uint32_t>(i);
    }
  });
}

}  // namespace dualmap::przybylski
