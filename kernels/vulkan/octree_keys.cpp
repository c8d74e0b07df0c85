// Vulkan branch of kernel "octree_keys" (kernels/octree_keys.cpp): shaders/octree_keys.comp in
// its three modes; the exclusive scan between the count and write passes, and the sort + unique
// of the cells, run on the host (TBB) with the kernel's own exclusive_scan / sort_unique.
#include <algorithm>
#include <string>

#include "host/core/error.hpp"
#include "host/vk/context.hpp"
#include "kernels/vulkan/dispatch.hpp"
#include "kernels/vulkan/kernels.hpp"

namespace dualmap::vulkan {
namespace {

using octree_keys::kNoKey;
using octree_keys::OctreeKeyParams;

/// The shader needs doubles and 64-bit integers (liboctomap's arithmetic, 64-bit codes).
void require_64bit() {
  const vk::Device& d = vk::context().device;
  if (!d.has_float64() || !d.has_int64())
    throw Error("vulkan", "octree_keys needs shaderFloat64 and shaderInt64, which " + d.name() +
                              " lacks (use --backend tbb)");
}

gpu::OctreeKeysPush make_push(const OctreeKeyParams& p, const Rays* rays, uint32_t mode) {
  gpu::OctreeKeysPush push{};
  push.p = p;
  push.mode = mode;
  if (rays) {
    push.per_ray_origin = rays->origins ? 1u : 0u;
    push.origin_x = rays->origin[0];
    push.origin_y = rays->origin[1];
    push.origin_z = rays->origin[2];
  }
  return push;
}

Binding in_floats(const float* p, size_t count) {
  return {const_cast<float*>(p), count * sizeof(float), Access::In};
}
constexpr Binding kUnused{nullptr, 0, Access::In};

/// What the count and write passes give for every ray.
struct RayPass {
  std::vector<uint64_t> offsets;   // n + 1: ray i owns cells [offsets[i], offsets[i+1])
  std::vector<uint64_t> cells;     // crossed cells, ray after ray
  std::vector<uint64_t> occupied;  // end cell per ray, kNoKey when none
  std::vector<uint32_t> flags;     // 1 ray outside, 2 end outside, 4 invalid
};

RayPass run_rays(const OctreeKeyParams& p, const Rays& rays, int threads) {
  require_64bit();
  const size_t n = rays.count;
  RayPass r;
  r.offsets.assign(n + 1, 0);
  r.occupied.assign(n, kNoKey);
  r.flags.assign(n, 0);
  const Binding origins = rays.origins ? in_floats(rays.origins, 3 * n) : kUnused;
  const gpu::OctreeKeysPush count = make_push(p, &rays, DUALMAP_OCTREE_RAY_COUNT);
  const Binding count_buffers[] = {in_floats(rays.ends, 3 * n), origins, output(r.occupied),
                                   output(r.offsets), kUnused, output(r.flags)};
  dispatch("octree_keys", count_buffers, &count, sizeof count, n, count.mode);
  r.offsets[n] = 0;
  const uint64_t total = exclusive_scan(Exec{Backend::Tbb, threads}, r.offsets);
  r.cells.resize(total);
  // Write pass in chunks of consecutive rays whose cells fit one storage buffer (a 480 x 640
  // scan crosses more cells than lavapipe's 128 MiB maxStorageBufferRange holds).
  size_t cap = g_ray_chunk_cells;
  if (cap == 0)
    cap = vk::context().device.properties().limits.maxStorageBufferRange / sizeof(uint64_t);
  for (size_t i0 = 0; i0 < n && total > 0;) {
    // Largest i1 with offsets[i1] - offsets[i0] <= cap (offsets are non-decreasing).
    const uint64_t limit = r.offsets[i0] + cap;
    size_t i1 = static_cast<size_t>(
        std::upper_bound(r.offsets.begin() + static_cast<std::ptrdiff_t>(i0) + 1,
                         r.offsets.begin() + static_cast<std::ptrdiff_t>(n) + 1, limit) -
        r.offsets.begin()) - 1;
    if (i1 == i0) i1 = i0 + 1;  // one ray over the cap: the dispatch reports the buffer size
    std::vector<uint64_t> off(r.offsets.begin() + static_cast<std::ptrdiff_t>(i0),
                              r.offsets.begin() + static_cast<std::ptrdiff_t>(i1) + 1);
    const uint64_t first = off.front();
    for (uint64_t& o : off) o -= first;
    if (off.back() > 0) {
      gpu::OctreeKeysPush write = make_push(p, &rays, DUALMAP_OCTREE_RAY_WRITE);
      write.p.count = static_cast<uint32_t>(i1 - i0);
      const Binding chunk_origins =
          rays.origins ? in_floats(rays.origins + 3 * i0, 3 * (i1 - i0)) : kUnused;
      const Binding write_buffers[] = {
          in_floats(rays.ends + 3 * i0, 3 * (i1 - i0)), chunk_origins, kUnused, input(off),
          {r.cells.data() + first, off.back() * sizeof(uint64_t), Access::Out}, kUnused};
      dispatch("octree_keys", write_buffers, &write, sizeof write, i1 - i0, write.mode);
    }
    i0 = i1;
  }
  return r;
}

}  // namespace

size_t g_ray_chunk_cells = 0;

void point_codes(const OctreeKeyParams& p, const float* xyz, size_t n, uint64_t* codes) {
  if (n == 0) return;
  require_64bit();
  const gpu::OctreeKeysPush push = make_push(p, nullptr, DUALMAP_OCTREE_POINT_CODES);
  const Binding buffers[] = {in_floats(xyz, 3 * n), kUnused, {codes, n * sizeof(uint64_t), Access::Out},
                             kUnused, kUnused, kUnused};
  dispatch("octree_keys", buffers, &push, sizeof push, n, push.mode);
}

std::vector<uint64_t> ray_cells_compacted(const OctreeKeyParams& p, const Rays& rays, int threads,
                                          std::vector<uint64_t>* offsets) {
  RayPass r = run_rays(p, rays, threads);
  if (offsets) *offsets = std::move(r.offsets);
  return std::move(r.cells);
}

RayKeys ray_keys(const OctreeKeyParams& p, const Rays& rays, int threads) {
  const Exec cpu{Backend::Tbb, threads};
  RayPass r = run_rays(p, rays, threads);
  RayKeys out;
  out.crossed = r.cells.size();
  for (uint32_t f : r.flags) {
    out.rays_outside += (f & 1) != 0;
    out.ends_outside += (f & 2) != 0;
    out.invalid += (f & 4) != 0;
  }
  for (uint64_t c : r.occupied)
    if (c != kNoKey) out.occupied.push_back(c);
  out.free = std::move(r.cells);
  sort_unique(cpu, out.occupied);
  sort_unique(cpu, out.free);
  subtract_sorted(out.free, out.occupied);  // a cell both hit and crossed is occupied
  return out;
}

}  // namespace dualmap::vulkan
