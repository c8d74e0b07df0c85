// Stage 1 of Przybylski & Putz §3: primary segmentation by region growing on surface normals.
#include <algorithm>
#include <cmath>

#include "host/seg/przybylski/edges.hpp"
#include "host/seg/przybylski/stages.hpp"

namespace dualmap::przybylski {
namespace {

bool has_normal(const Normals& normals, size_t i) { return std::isfinite(normals.n[3 * i]); }

/// Vertices with a normal, most planar first (counting sort on the planarity score into 256
/// buckets, index order inside a bucket: O(n) and deterministic).
std::vector<uint32_t> seed_order(const Scan& scan, const Normals& normals) {
  const size_t n = scan.size();
  const bool scored = normals.planarity.size() == n;
  float top = 0.0f;
  if (scored)
    for (size_t i = 0; i < n; ++i)
      if (std::isfinite(normals.planarity[i])) top = std::max(top, normals.planarity[i]);
  constexpr int kBuckets = 256;
  auto bucket = [&](size_t i) {
    if (!scored || !(top > 0.0f)) return 0;
    const float p = normals.planarity[i];
    if (!std::isfinite(p)) return kBuckets - 1;
    return std::min(kBuckets - 1, static_cast<int>(p / top * (kBuckets - 1)));
  };
  std::vector<uint32_t> start(kBuckets + 1, 0);
  for (size_t i = 0; i < n; ++i)
    if (scan.valid(i) && has_normal(normals, i)) ++start[bucket(i) + 1];
  for (int b = 0; b < kBuckets; ++b) start[b + 1] += start[b];
  std::vector<uint32_t> order(start[kBuckets]);
  for (size_t i = 0; i < n; ++i)
    if (scan.valid(i) && has_normal(normals, i)) order[start[bucket(i)]++] = static_cast<uint32_t>(i);
  return order;
}

}  // namespace

std::vector<int32_t> primary_segmentation(const Scan& scan, const Mesh& mesh,
                                          const Normals& normals, const PrzybylskiParams& params,
                                          int& count) {
  const EdgeMasks masks = edge_masks(Exec{Backend::Serial, 1}, scan, mesh, normals, params);
  return primary_segmentation(scan, mesh, normals, masks, params, count);
}

std::vector<int32_t> primary_segmentation(const Scan& scan, const Mesh& mesh,
                                          const Normals& normals, const EdgeMasks& masks,
                                          const PrzybylskiParams& params, int& count) {
  const size_t n = scan.size();
  std::vector<int32_t> label(n, 0);
  count = 0;
  const float* nrm = normals.n.data();
  std::vector<uint32_t> stack;
  stack.reserve(1024);
  const NeighbourSteps steps(mesh);
  for (uint32_t seed : seed_order(scan, normals)) {
    if (label[seed] != 0) continue;
    const int32_t id = ++count;
    label[seed] = id;
    const float sx = nrm[3 * seed], sy = nrm[3 * seed + 1], sz = nrm[3 * seed + 2];
    stack.push_back(seed);
    // The paper's recursive growth, with an explicit stack: the popped point is the "current"
    // point whose normal the four conditions compare against. Conditions 2-4 depend on the
    // edge alone and were evaluated for every edge beforehand (masks.primary).
    while (!stack.empty()) {
      const size_t cur = stack.back();
      stack.pop_back();
      for_each_masked(steps, cur, masks.primary[cur], [&](size_t nb) {
        if (label[nb] != 0) return;  // condition 1: not in a segment yet
        // Added to §3: nor may it drift far from the seed's normal (normals blurred across a
        // crease would otherwise lead the growth round the corner step by small step).
        const float dot_seed = sx * nrm[3 * nb] + sy * nrm[3 * nb + 1] + sz * nrm[3 * nb + 2];
        if (!(std::fabs(dot_seed) > params.min_seed_normal_dot)) return;
        label[nb] = id;
        stack.push_back(static_cast<uint32_t>(nb));
      });
    }
  }
  return label;
}

}  // namespace dualmap::przybylski
