// Cell sets of a scan through a bitmap of its key box (kernels/cell_bitmap.hpp): ray_keys_bitmap
// and point_cells, declared in kernels/octree_keys.hpp. Neighbouring rays of one scan cross the
// same cells again and again (4.4 M crossed, 0.7 M distinct for the 65k-ray room scan), so
// instead of writing every crossed cell and sorting, each ray walk (kernels/octree_ray_walk.hpp)
// sets the bits of its cells in one bitmap shared by all threads: the set union does not depend
// on the thread count or on the order of the rays.
#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <mutex>
#include <numeric>

#include "kernels/cell_bitmap.hpp"
#include "kernels/huge_pages.hpp"
#include "kernels/octree_keys.hpp"
#include "kernels/octree_ray_walk.hpp"
#include "kernels/octree_ray_walk_simd.hpp"

namespace dualmap {

using octree_keys::kNoKey;
using octree_keys::OctreeKeyParams;

namespace {

constexpr size_t kWalkBlock = 512;  // rays / points per fixed block

}  // namespace

RayKeys ray_keys_bitmap(const Exec& exec, const OctreeGrid& grid, const Rays& rays,
                        double max_range, uint64_t max_cells) {
  const OctreeKeyParams p = make_key_params(grid, max_range, rays.count);
  const size_t n = rays.count;
  auto origin_of = [&](size_t i) { return rays.origins ? rays.origins + 3 * i : rays.origin; };
  // Chunks of rays as the back-end splits them (parallel_for_chunks: about 1024 rays each).
  // Only order-independent results leave a chunk (box union, set bits, sorted spill, sums), so
  // nothing depends on the split or the thread count.
  std::mutex merge_mutex;

  // Pass 1: each ray's segment, occupied cell and flags; the key box of all walked segments.
  HugeVector<octree_keys::RaySegment> seg(n);
  cell_bitmap::KeyBox box;
  parallel_for_chunks(exec, n, [&](size_t begin, size_t end) {
    cell_bitmap::KeyBox chunk_box;
    for (size_t i = begin; i < end; ++i) {
      seg[i] = octree_keys::ray_segment(p, origin_of(i), rays.ends + 3 * i);
      if (!seg[i].walk) continue;
      chunk_box.add(seg[i].key_origin);
      chunk_box.add(seg[i].key_end);
    }
    std::lock_guard<std::mutex> lock(merge_mutex);
    box.add(chunk_box);
  });
  box.pad(1, 2u * p.half_size);  // one cell of margin for rounding at the segment ends
  uint64_t centre[3];
  box.mean(centre);
  // A box of at most kRayByteMapMaxCells (and within max_cells) is walked into a byte map by
  // the vectorized walk, then packed into the bitmap; a larger one is marked bit by bit in a
  // bitmap of at most max_cells around the mean key.
  const bool bytes = cell_bitmap::brick_cells(box) <= std::min(kRayByteMapMaxCells, max_cells);
  cell_bitmap::Bitmap bitmap(bytes ? box : cell_bitmap::choose_box(box, centre, max_cells));

  // Pass 2: walk every segment, mark its cells. A cell outside the box (long rays of a large
  // scan) goes to the spill list, sorted and merged at the end. With one thread the marks are
  // plain stores; with several, relaxed atomic ones.
  const bool shared = !(thread_count(exec) == 1 || exec.backend == Backend::Serial);
  uint64_t crossed = 0;
  std::vector<uint64_t> spilled;
  auto walk_chunk = [&](size_t begin, size_t end, auto&& walk) {
    std::vector<uint64_t> spill;
    auto to_spill = [&spill](int32_t x, int32_t y, int32_t z) {
      const uint32_t key[3] = {static_cast<uint32_t>(x), static_cast<uint32_t>(y),
                               static_cast<uint32_t>(z)};
      spill.push_back(octree_keys::morton_encode(key));
    };
    const uint64_t count = walk(begin, end, to_spill);
    std::lock_guard<std::mutex> lock(merge_mutex);
    crossed += count;
    spilled.insert(spilled.end(), spill.begin(), spill.end());
  };
  auto run = [&](auto&& walk) {
    if (!shared) walk_chunk(0, n, walk);
    else parallel_for_chunks(exec, n, [&](size_t b, size_t e) { walk_chunk(b, e, walk); });
  };
  if (bytes) {
    cell_bitmap::ByteMap map(bitmap);
    const auto view = octree_keys::ByteMapView::of(map, p);
    auto walk = [&](size_t begin, size_t end, auto& to_spill) {
      return shared ? octree_keys::walk_segments_bytes<true>(p, seg.data(), begin, end,
                                                             origin_of, view, to_spill)
                    : octree_keys::walk_segments_bytes<false>(p, seg.data(), begin, end,
                                                              origin_of, view, to_spill);
    };
    run(walk);
    bitmap.or_bytes(exec, map.data());
  } else {
    auto walk = [&](size_t begin, size_t end, auto& to_spill) {
      auto by_bits = [&](const auto& marker) {
        auto mark = [&](int32_t x, int32_t y, int32_t z) {
          if (!marker.mark(static_cast<uint32_t>(x), static_cast<uint32_t>(y),
                           static_cast<uint32_t>(z))) [[unlikely]]
            to_spill(x, y, z);
        };
        uint64_t count = 0;
        for (size_t i = begin; i < end; ++i)
          if (seg[i].walk) count += octree_keys::walk_segment(p, origin_of(i), seg[i], mark);
        return count;
      };
      return shared ? by_bits(bitmap.marker<true>()) : by_bits(bitmap.marker<false>());
    };
    run(walk);
  }

  RayKeys out;
  out.crossed = crossed;
  std::vector<uint64_t> occupied;
  occupied.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    out.rays_outside += seg[i].ray_outside;
    out.ends_outside += seg[i].end_outside;
    out.invalid += seg[i].invalid;
    if (seg[i].occupied != kNoKey) occupied.push_back(seg[i].occupied);
  }
  sort_unique(exec, occupied);
  // OctoMap's "prefer occupied": clear the occupied cells from the free bits.
  for (uint64_t code : occupied) bitmap.clear_code(code);
  std::vector<uint64_t> free_cells = bitmap.sorted_codes(exec);

  if (!spilled.empty()) {
    sort_unique(exec, spilled);
    subtract_sorted(spilled, occupied);
    std::vector<uint64_t> merged;
    merged.reserve(free_cells.size() + spilled.size());
    std::merge(free_cells.begin(), free_cells.end(), spilled.begin(), spilled.end(),
               std::back_inserter(merged));
    free_cells.swap(merged);  // disjoint: spilled cells are outside the box
  }
  out.free = std::move(free_cells);
  out.occupied = std::move(occupied);
  return out;
}

}  // namespace dualmap

namespace dualmap {

PointKeys point_cells(const Exec& exec, const OctreeGrid& grid, const float* xyz, size_t n,
                      uint64_t max_cells) {
  const OctreeKeyParams p = make_key_params(grid, -1.0, n);
  PointKeys out;
  if (exec.backend != Backend::Vulkan) {
    const size_t blocks = (n + kWalkBlock - 1) / kWalkBlock;
    std::vector<cell_bitmap::KeyBox> block_box(blocks);
    std::vector<uint32_t> block_missing(blocks);
    parallel_for(exec, blocks, [&](size_t b) {
      cell_bitmap::KeyBox box;
      uint32_t missing = 0;
      for (size_t i = b * kWalkBlock, e = std::min(n, i + kWalkBlock); i < e; ++i) {
        uint32_t k[3];
        if (octree_keys::point_to_key(p, xyz + 3 * i, k)) box.add(k);
        else ++missing;
      }
      block_box[b] = box;
      block_missing[b] = missing;
    });
    cell_bitmap::KeyBox box;
    for (const auto& b : block_box) box.add(b);
    box.pad(0, 2u * p.half_size);
    uint64_t centre[3];
    box.mean(centre);
    cell_bitmap::Bitmap bitmap(cell_bitmap::choose_box(box, centre, max_cells));
    std::vector<std::vector<uint64_t>> overflow(blocks);  // points outside the bitmap's box
    parallel_for(exec, blocks, [&](size_t b) {
      if (block_missing[b] == std::min(n - b * kWalkBlock, kWalkBlock)) return;
      const auto marker = bitmap.marker<true>();
      for (size_t i = b * kWalkBlock, e = std::min(n, i + kWalkBlock); i < e; ++i) {
        uint32_t k[3];
        if (octree_keys::point_to_key(p, xyz + 3 * i, k) && !marker.mark(k[0], k[1], k[2]))
          overflow[b].push_back(octree_keys::morton_encode(k));
      }
    });
    out.code = bitmap.sorted_codes(exec);
    std::vector<uint64_t> spilled;
    for (const auto& o : overflow) spilled.insert(spilled.end(), o.begin(), o.end());
    if (!spilled.empty()) {
      sort_unique(exec, spilled);
      std::vector<uint64_t> merged;
      reserve_huge(merged, out.code.size() + spilled.size());
      std::merge(out.code.begin(), out.code.end(), spilled.begin(), spilled.end(),
                 std::back_inserter(merged));  // disjoint: spilled cells are outside the box
      out.code.swap(merged);
    }
    for (size_t b = 0; b < blocks; ++b) {
      if (block_missing[b] == 0) continue;
      for (size_t i = b * kWalkBlock, e = std::min(n, i + kWalkBlock); i < e; ++i) {
        uint32_t k[3];
        if (octree_keys::point_to_key(p, xyz + 3 * i, k)) continue;
        const float* q = xyz + 3 * i;
        if (std::isfinite(q[0]) && std::isfinite(q[1]) && std::isfinite(q[2])) ++out.outside;
        else ++out.invalid;
      }
    }
    return out;
  }
  out = point_keys(exec, grid, xyz, n);
  sort_unique(exec, out.code);
  if (!out.code.empty() && out.code.back() == kNoKey) out.code.pop_back();
  return out;
}

}  // namespace dualmap
