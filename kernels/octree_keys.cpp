#include "kernels/octree_keys.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "host/core/error.hpp"
#if DUALMAP_HAVE_VULKAN
#include "kernels/vulkan/kernels.hpp"
#endif

namespace dualmap {

using octree_keys::kNoKey;
using octree_keys::OctreeKeyParams;

namespace {

void require_cpu(const Exec& exec) {
#if DUALMAP_HAVE_VULKAN
  (void)exec;  // the entry points below dispatch Backend::Vulkan themselves
#else
  if (exec.backend == Backend::Vulkan)
    throw Error("--backend vulkan", "this build has no Vulkan back-end "
                                    "(use serial, tbb or openmp)");
#endif
}

const float* ray_origin(const Rays& rays, size_t i) {
  return rays.origins ? rays.origins + 3 * i : rays.origin;
}

constexpr size_t kBlock = size_t{1} << 15;  // fixed work blocks: results never depend on threads

size_t block_count(size_t n) { return (n + kBlock - 1) / kBlock; }

}  // namespace

double OctreeGrid::side() const { return std::ldexp(resolution, depth); }

OctreeKeyParams make_key_params(const OctreeGrid& grid, double max_range, size_t count) {
  if (!(std::isfinite(grid.resolution) && grid.resolution > 0.0))
    throw Error("octree", "resolution must be a positive number of metres, got " +
                              std::to_string(grid.resolution));
  if (grid.depth < 1 || grid.depth > 16)
    throw Error("octree", "depth must be in 1..16 (OctoMap's limit), got " +
                              std::to_string(grid.depth));
  OctreeKeyParams p{};
  p.resolution = grid.resolution;
  p.inv_resolution = 1.0 / grid.resolution;
  p.max_range = max_range;
  p.depth = static_cast<uint32_t>(grid.depth);
  p.half_size = 1u << (grid.depth - 1);
  p.count = static_cast<uint32_t>(std::min<size_t>(count, 0xffffffffu));
  return p;
}

PointKeys point_keys(const Exec& exec, const OctreeGrid& grid, const float* xyz, size_t n) {
  require_cpu(exec);
  const OctreeKeyParams p = make_key_params(grid, -1.0, n);
  PointKeys out;
  out.code.resize(n);
#if DUALMAP_HAVE_VULKAN
  if (exec.backend == Backend::Vulkan) vulkan::point_codes(p, xyz, n, out.code.data());
  else
#endif
    parallel_for(exec, n, [&](size_t i) { out.code[i] = octree_keys::point_code(p, xyz + 3 * i); });
  for (size_t i = 0; i < n; ++i) {
    if (out.code[i] != kNoKey) continue;
    const float* q = xyz + 3 * i;
    if (std::isfinite(q[0]) && std::isfinite(q[1]) && std::isfinite(q[2])) ++out.outside;
    else ++out.invalid;
  }
  return out;
}

uint64_t exclusive_scan(const Exec& exec, std::vector<uint64_t>& counts) {
  const size_t n = counts.size();
  const size_t blocks = block_count(n);
  std::vector<uint64_t> block_sum(blocks, 0);
  parallel_for(exec, blocks, [&](size_t b) {
    uint64_t s = 0;
    for (size_t i = b * kBlock, e = std::min(n, i + kBlock); i < e; ++i) s += counts[i];
    block_sum[b] = s;
  });
  uint64_t total = 0;
  for (auto& s : block_sum) {
    const uint64_t v = s;
    s = total;
    total += v;
  }
  parallel_for(exec, blocks, [&](size_t b) {
    uint64_t run = block_sum[b];
    for (size_t i = b * kBlock, e = std::min(n, i + kBlock); i < e; ++i) {
      const uint64_t v = counts[i];
      counts[i] = run;
      run += v;
    }
  });
  return total;
}

std::vector<uint64_t> ray_cells_compacted(const Exec& exec, const OctreeGrid& grid,
                                          const Rays& rays, double max_range,
                                          std::vector<uint64_t>* offsets) {
  require_cpu(exec);
  const OctreeKeyParams p = make_key_params(grid, max_range, rays.count);
#if DUALMAP_HAVE_VULKAN
  if (exec.backend == Backend::Vulkan)
    return vulkan::ray_cells_compacted(p, rays, exec.threads, offsets);
#endif
  const size_t n = rays.count;
  std::vector<uint64_t> off(n + 1, 0);
  // Count pass.
  parallel_for(exec, n, [&](size_t i) {
    off[i] = octree_keys::ray_cells(p, ray_origin(rays, i), rays.ends + 3 * i, nullptr, 0)
                 .free_count;
  });
  off[n] = 0;
  const uint64_t total = exclusive_scan(exec, off);
  // Write pass: ray i owns [off[i], off[i+1]).
  std::vector<uint64_t> cells(total);
  parallel_for(exec, n, [&](size_t i) {
    const uint64_t begin = off[i];
    const uint64_t cap = off[i + 1] - begin;
    octree_keys::ray_cells(p, ray_origin(rays, i), rays.ends + 3 * i, cells.data() + begin,
                           static_cast<uint32_t>(cap));
  });
  if (offsets) *offsets = std::move(off);
  return cells;
}

namespace {

constexpr size_t kRayBlock = 256;         // rays per block of the free-cell compaction
constexpr size_t kFilterSize = 4096;      // direct-mapped "seen recently" filter per block

size_t filter_slot(uint64_t code) {
  return static_cast<size_t>((code * 0x9e3779b97f4a7c15ull) >> 52) & (kFilterSize - 1);
}

}  // namespace

RayKeys ray_keys(const Exec& exec, const OctreeGrid& grid, const Rays& rays, double max_range) {
  require_cpu(exec);
#if DUALMAP_HAVE_VULKAN
  if (exec.backend == Backend::Vulkan)
    return vulkan::ray_keys(make_key_params(grid, max_range, rays.count), rays, exec.threads);
#endif
  return ray_keys_bitmap(exec, grid, rays, max_range);
}

RayKeys ray_keys_sorted(const Exec& exec, const OctreeGrid& grid, const Rays& rays,
                        double max_range) {
  const OctreeKeyParams p = make_key_params(grid, max_range, rays.count);
  const size_t n = rays.count;
  const size_t blocks = (n + kRayBlock - 1) / kRayBlock;
  RayKeys out;
  std::vector<uint64_t> occupied(n);
  std::vector<uint8_t> flags(n);
  std::vector<std::vector<uint64_t>> block_cells(blocks);
  std::vector<uint64_t> block_off(blocks + 1, 0), block_crossed(blocks, 0);
  // One pass per fixed block of consecutive rays: each ray's cells (segment_cells), minus those
  // the block's filter saw already (neighbouring rays cross the same cells near the sensor).
  // Blocks never depend on the thread count, so neither does the concatenation.
  parallel_for(exec, blocks, [&](size_t blk) {
    std::vector<uint64_t> filter(kFilterSize, kNoKey);
    std::vector<uint64_t> ray(256);
    auto& cells = block_cells[blk];
    for (size_t i = blk * kRayBlock, e = std::min(n, i + kRayBlock); i < e; ++i) {
      const float* o = ray_origin(rays, i);
      const float* end = rays.ends + 3 * i;
      auto r = octree_keys::ray_cells(p, o, end, ray.data(), static_cast<uint32_t>(ray.size()));
      if (r.free_count > ray.size()) {
        ray.resize(r.free_count);
        r = octree_keys::ray_cells(p, o, end, ray.data(), static_cast<uint32_t>(ray.size()));
      }
      occupied[i] = r.occupied;
      flags[i] = static_cast<uint8_t>((r.ray_outside ? 1 : 0) | (r.end_outside ? 2 : 0) |
                                      (r.invalid ? 4 : 0));
      block_crossed[blk] += r.free_count;
      for (uint32_t k = 0; k < r.free_count; ++k) {
        uint64_t& slot = filter[filter_slot(ray[k])];
        if (slot == ray[k]) continue;
        slot = ray[k];
        cells.push_back(ray[k]);
      }
    }
    block_off[blk] = cells.size();
  });
  for (uint64_t c : block_crossed) out.crossed += c;
  for (uint8_t f : flags) {
    out.rays_outside += (f & 1) != 0;
    out.ends_outside += (f & 2) != 0;
    out.invalid += (f & 4) != 0;
  }
  block_off[blocks] = 0;
  out.free.resize(exclusive_scan(Exec{Backend::Serial, 1}, block_off));
  parallel_for(exec, blocks, [&](size_t blk) {
    std::copy(block_cells[blk].begin(), block_cells[blk].end(), out.free.begin() + block_off[blk]);
  });
  // Occupied: compact the valid end cells (prefix sum over flags), then sort + unique.
  std::vector<uint64_t> occ_off(n + 1, 0);
  parallel_for(exec, n, [&](size_t i) { occ_off[i] = occupied[i] != kNoKey; });
  occ_off[n] = 0;
  out.occupied.resize(exclusive_scan(exec, occ_off));
  parallel_for(exec, n, [&](size_t i) {
    if (occupied[i] != kNoKey) out.occupied[occ_off[i]] = occupied[i];
  });
  sort_unique(exec, out.occupied);
  sort_unique(exec, out.free);
  subtract_sorted(out.free, out.occupied);
  return out;
}

void subtract_sorted(std::vector<uint64_t>& a, const std::vector<uint64_t>& b) {
  size_t w = 0, j = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    while (j < b.size() && b[j] < a[i]) ++j;
    if (j < b.size() && b[j] == a[i]) continue;
    a[w++] = a[i];
  }
  a.resize(w);
}

}  // namespace dualmap
