#pragma once
// The points of each segment as one array grouped by label (CSR), each segment's points in
// ascending index order: a per-segment loop over them visits the same points in the same order
// as a scan-wide loop filtered by label, so per-segment tasks give the same sums.
#include <cstdint>
#include <vector>

namespace dualmap::przybylski {

struct SegmentPoints {
  std::vector<uint32_t> offset;  ///< segment k (1-based) holds index[offset[k-1] .. offset[k])
  std::vector<uint32_t> index;
  size_t size(int k) const { return offset[k] - offset[k - 1]; }
};

/// Groups the points with label 1..count (others are left out).
inline SegmentPoints group_by_label(const std::vector<int32_t>& label, int count) {
  SegmentPoints g;
  g.offset.assign(count + 1, 0);
  for (int32_t l : label)
    if (l > 0 && l <= count) ++g.offset[l];
  for (int k = 0; k < count; ++k) g.offset[k + 1] += g.offset[k];
  g.index.resize(g.offset[count]);
  std::vector<uint32_t> fill(g.offset.begin(), g.offset.end() - 1);
  for (size_t i = 0; i < label.size(); ++i)
    if (label[i] > 0 && label[i] <= count) g.index[fill[label[i] - 1]++] = static_cast<uint32_t>(i);
  return g;
}

}  // namespace dualmap::przybylski
