// Stage 1 of Przybylski & Putz §3: primary segmentation by region growing on surface normals.
#include <algorithm>
#include <cmath>

#include "host/seg/przybylski/edges.hpp"
#include "host/seg/przybylski/stages.hpp"
#include "host/seg/przybylski/tasks.hpp"

namespace dualmap::przybylski {
namespace {

bool has_normal(const Normals& normals, size_t i) { return std::isfinite(normals.n[3 * i]); }

/// Vertices with a normal, most planar first (counting sort on the planarity score into 256
/// buckets, index order inside a bucket: O(n) and deterministic). The top score and each
/// vertex's bucket are found on exec's back-end (a maximum and per-vertex values: the same on
/// every one), the sort itself is two plain passes.
/// The order is written into `order` (its buffer reused).
void seed_order(const Exec& exec, const Scan& scan, const Normals& normals,
                std::vector<uint32_t>& order) {
  const size_t n = scan.size();
  const bool scored = normals.planarity.size() == n;
  const float* const score = normals.planarity.data();
  float top = 0.0f;
  if (scored) {  // the maximum of fixed blocks' maxima: exact in any order
    constexpr size_t kBlock = 4096;
    std::vector<float> block_top((n + kBlock - 1) / kBlock, 0.0f);
    parallel_for_tasks(exec, block_top.size(), [&](size_t b) {
      float t = 0.0f;
      for (size_t i = b * kBlock; i < std::min(n, (b + 1) * kBlock); ++i)
        if (std::isfinite(score[i])) t = std::max(t, score[i]);
      block_top[b] = t;
    });
    for (float t : block_top) top = std::max(top, t);
  }
  constexpr int kBuckets = 256;
  constexpr uint16_t kNoSeed = 0xffff;
  // Scratch kept across calls on the calling thread; the work items use the pointer.
  static thread_local std::vector<uint16_t> bucket_of;
  bucket_of.resize(n);
  uint16_t* const key = bucket_of.data();
  parallel_for(exec, n, [&](size_t i) {
    int b = 0;
    if (!(scan.valid(i) && has_normal(normals, i))) {
      key[i] = kNoSeed;
      return;
    }
    if (scored && top > 0.0f) {
      const float p = score[i];
      b = std::isfinite(p) ? std::min(kBuckets - 1, static_cast<int>(p / top * (kBuckets - 1)))
                           : kBuckets - 1;
    }
    key[i] = static_cast<uint16_t>(b);
  });
  std::vector<uint32_t> start(kBuckets + 2, 0);  // bucket kNoSeed counts into start[kBuckets + 1]
  for (size_t i = 0; i < n; ++i) ++start[std::min<int>(key[i], kBuckets) + 1];
  for (int b = 0; b < kBuckets; ++b) start[b + 1] += start[b];
  order.resize(start[kBuckets]);
  for (size_t i = 0; i < n; ++i)
    if (key[i] != kNoSeed) order[start[key[i]]++] = static_cast<uint32_t>(i);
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
  return primary_segmentation(Exec{Backend::Serial, 1}, scan, mesh, normals, masks, params, count);
}

std::vector<int32_t> primary_segmentation(const Exec& exec, const Scan& scan, const Mesh& mesh,
                                          const Normals& normals, const EdgeMasks& masks,
                                          const PrzybylskiParams& params, int& count) {
  std::vector<int32_t> label;
  primary_segmentation(exec, scan, mesh, normals, masks, params, label, count);
  return label;
}

void primary_segmentation(const Exec& exec, const Scan& scan, const Mesh& mesh,
                          const Normals& normals, const EdgeMasks& masks,
                          const PrzybylskiParams& params, std::vector<int32_t>& label, int& count) {
  const size_t n = scan.size();
  label.assign(n, 0);
  count = 0;
  const float* nrm = normals.n.data();
  std::vector<uint32_t> stack;
  stack.reserve(1024);
  const NeighbourSteps steps(mesh);
  static thread_local std::vector<uint32_t> order;  // kept across calls: no fresh pages
  seed_order(exec, scan, normals, order);
  for (uint32_t seed : order) {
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
}

}  // namespace dualmap::przybylski
