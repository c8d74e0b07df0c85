#include "kernels/octree_keys.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "host/core/error.hpp"
#include "kernels/cpu_clones.hpp"
#include "kernels/grid_loop.hpp"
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

namespace {

/// One axis of point_code: the key of coordinate f (coord_to_key) and whether it is inside,
/// branch-free: an outside (or NaN) coordinate is replaced by 0 before the conversion to int,
/// so the conversion never overflows; floor is truncation corrected for negatives.
[[gnu::always_inline]] inline uint64_t axis_key(float f, double inv, double half, int32_t ihalf,
                                                 uint64_t& inside) {
  const double s = inv * static_cast<double>(f);
  const bool ok = (s >= -half) & (s < half);  // NaN fails too
  const double sc = ok ? s : 0.0;
  const int32_t t = static_cast<int32_t>(sc);
  const int32_t k = t - (static_cast<double>(t) > sc ? 1 : 0);
  inside &= uint64_t{0} - static_cast<uint64_t>(ok);  // all ones or 0 (a select here stays a branch)
  return static_cast<uint64_t>(static_cast<uint32_t>(k + ihalf));
}

/// octree_keys::spread_bits3 on a key already below 2^21.
[[gnu::always_inline]] inline uint64_t spread3(uint64_t x) {
  return octree_keys::spread_bits3(static_cast<uint32_t>(x));
}

/// octree_keys::point_code of points [b, e) into code, and their outside / invalid counts, in
/// a form GCC vectorizes (no branch, no libm): the same double products and comparisons as
/// coord_to_key, the same Morton code (test OctreeKeys.PointKeysEqualElementFunction).
[[gnu::always_inline]] inline void point_codes_range(const OctreeKeyParams& p,
                                                      const float* __restrict xyz, size_t b,
                                                      size_t e, uint64_t* __restrict code,
                                                      size_t& outside, size_t& invalid) {
  const double inv = p.inv_resolution;
  const double half = static_cast<double>(p.half_size);
  const int32_t ihalf = static_cast<int32_t>(p.half_size);
  uint64_t n_out = 0, n_bad = 0;
  for (size_t i = b; i < e; ++i) {
    const float x = xyz[3 * i], y = xyz[3 * i + 1], z = xyz[3 * i + 2];
    uint64_t in = ~uint64_t{0};
    const uint64_t kx = axis_key(x, inv, half, ihalf, in);
    const uint64_t ky = axis_key(y, inv, half, ihalf, in);
    const uint64_t kz = axis_key(z, inv, half, ihalf, in);
    const uint64_t morton = spread3(kx) | (spread3(ky) << 1) | (spread3(kz) << 2);
    code[i] = (morton & in) | (octree_keys::kNoKey & ~in);
    // finite <=> |v| <= FLT_MAX (false for NaN and +-inf): std::isfinite without libm
    const bool finite = (std::fabs(x) <= 3.40282347e38f) & (std::fabs(y) <= 3.40282347e38f) &
                        (std::fabs(z) <= 3.40282347e38f);
    n_out += (finite ? uint64_t{1} : uint64_t{0}) & ~in;
    n_bad += finite ? uint64_t{0} : uint64_t{1};
  }
  outside = static_cast<size_t>(n_out);
  invalid = static_cast<size_t>(n_bad);
}

/// point_codes_range compiled for AVX-512 / AVX2 where the CPU has them (kernels/cpu_clones.hpp):
/// integer and IEEE double operations, the same results on every clone.
DUALMAP_CPU_CLONES void point_codes_block(const OctreeKeyParams& p, const float* xyz, size_t b,
                                          size_t e, uint64_t* code, size_t* outside,
                                          size_t* invalid) {
  point_codes_range(p, xyz, b, e, code, *outside, *invalid);
}

constexpr size_t kPointBlock = size_t{1} << 14;  // points per task (fixed: counts are sums)

}  // namespace

void point_keys_into(const Exec& exec, const OctreeGrid& grid, const float* xyz, size_t n,
                     PointKeys& out) {
  require_cpu(exec);
  const OctreeKeyParams p = make_key_params(grid, -1.0, n);
  out.code.resize(n);
  out.outside = 0;
  out.invalid = 0;
#if DUALMAP_HAVE_VULKAN
  if (exec.backend == Backend::Vulkan) {
    vulkan::point_codes(p, xyz, n, out.code.data());
    for (size_t i = 0; i < n; ++i) {
      if (out.code[i] != kNoKey) continue;
      const float* q = xyz + 3 * i;
      if (std::isfinite(q[0]) && std::isfinite(q[1]) && std::isfinite(q[2])) ++out.outside;
      else ++out.invalid;
    }
    return;
  }
#endif
  const int blocks = static_cast<int>((n + kPointBlock - 1) / kPointBlock);
  if (blocks <= 1 || thread_count(exec) == 1) {
    point_codes_block(p, xyz, 0, n, out.code.data(), &out.outside, &out.invalid);
    return;
  }
  // Fixed blocks in the cached arena (kernels/grid_loop.hpp); per-block counts summed after.
  std::vector<size_t> counts(2 * static_cast<size_t>(blocks), 0);
  struct Job {
    const OctreeKeyParams* p;
    const float* xyz;
    size_t n;
    uint64_t* code;
    size_t* counts;
  } job{&p, xyz, n, out.code.data(), counts.data()};
  detail::run_blocks(exec, blocks, [](void* ctx, int blk) {
    const Job& j = *static_cast<const Job*>(ctx);
    const size_t b = static_cast<size_t>(blk) * kPointBlock;
    const size_t e = std::min(j.n, b + kPointBlock);
    point_codes_block(*j.p, j.xyz, b, e, j.code, &j.counts[2 * blk], &j.counts[2 * blk + 1]);
  }, &job);
  for (int blk = 0; blk < blocks; ++blk) {
    out.outside += counts[2 * blk];
    out.invalid += counts[2 * blk + 1];
  }
}

PointKeys point_keys(const Exec& exec, const OctreeGrid& grid, const float* xyz, size_t n) {
  PointKeys out;
  point_keys_into(exec, grid, xyz, n, out);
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
