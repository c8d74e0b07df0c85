// ray_keys through a bitmap of the scan's bounding box (declared in kernels/octree_keys.hpp).
// Neighbouring rays of one scan cross the same cells again and again (4.4 M crossed, 0.7 M
// distinct for the 65k-ray room scan), so instead of writing every crossed cell and sorting, each
// ray walk (kernels/octree_ray_walk.hpp) sets the bit of its cells in one bitmap shared by all
// threads: the set union does not depend on the thread count or the order of the rays. The
// bitmap is laid out in bricks of 8^3 cells, each brick's 512 bits in Morton order, so the
// codes come out sorted by sorting only the non-empty bricks.
#include <algorithm>
#include <atomic>
#include <bit>
#include <numeric>

#include "kernels/huge_pages.hpp"
#include "kernels/octree_keys.hpp"
#include "kernels/octree_ray_walk.hpp"

namespace dualmap {

using octree_keys::kNoKey;
using octree_keys::OctreeKeyParams;

namespace {

constexpr size_t kWalkBlock = 512;  // rays per fixed block (per-block counters, overflow lists)

struct KeyBox {
  uint32_t lo[3] = {0xffffffffu, 0xffffffffu, 0xffffffffu};
  uint32_t hi[3] = {0, 0, 0};
  bool empty() const { return lo[0] > hi[0]; }
  void add(const uint32_t k[3]) {
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], k[a]);
      hi[a] = std::max(hi[a], k[a]);
    }
  }
  void add(const KeyBox& b) {
    if (b.empty()) return;
    add(b.lo);
    add(b.hi);
  }
};

/// Brick layout of the box: cell (x,y,z) -> bit index = bx[x] + by[y] + bz[z].
struct BrickLayout {
  uint32_t lo[3];        // first key of the box per axis, a multiple of 8
  uint32_t bricks[3];    // bricks per axis
  uint64_t cells;        // 512 per brick
  std::vector<uint32_t> axis[3];  // per axis: brick offset * 512 + the axis's Morton bits

  BrickLayout(const KeyBox& box) {
    cells = 512;
    for (int a = 0; a < 3; ++a) {
      lo[a] = box.lo[a] & ~7u;
      bricks[a] = ((box.hi[a] - lo[a]) >> 3) + 1;
      cells *= bricks[a];
    }
  }
  void build() {
    const uint64_t stride[3] = {512, 512ull * bricks[0], 512ull * bricks[0] * bricks[1]};
    for (int a = 0; a < 3; ++a) {
      axis[a].resize(8ull * bricks[a]);
      for (uint32_t i = 0; i < axis[a].size(); ++i)
        axis[a][i] = static_cast<uint32_t>((i >> 3) * stride[a] +
                                           (octree_keys::spread_bits3(i & 7) << a));
    }
  }
};

}  // namespace

bool ray_keys_bitmap(const Exec& exec, const OctreeGrid& grid, const Rays& rays, double max_range,
                     RayKeys& out, uint64_t max_cells) {
  const OctreeKeyParams p = make_key_params(grid, max_range, rays.count);
  const size_t n = rays.count;
  const size_t blocks = (n + kWalkBlock - 1) / kWalkBlock;
  auto origin_of = [&](size_t i) { return rays.origins ? rays.origins + 3 * i : rays.origin; };

  // Pass 1: each ray's segment, occupied cell and flags; the key box of all walked segments.
  HugeVector<octree_keys::RaySegment> seg(n);
  std::vector<KeyBox> block_box(blocks);
  parallel_for(exec, blocks, [&](size_t b) {
    KeyBox box;
    for (size_t i = b * kWalkBlock, e = std::min(n, i + kWalkBlock); i < e; ++i) {
      seg[i] = octree_keys::ray_segment(p, origin_of(i), rays.ends + 3 * i);
      if (!seg[i].walk) continue;
      box.add(seg[i].key_origin);
      box.add(seg[i].key_end);
    }
    block_box[b] = box;
  });
  KeyBox box;
  for (const KeyBox& b : block_box) box.add(b);
  const uint32_t size = 2u * p.half_size;
  if (!box.empty())
    for (int a = 0; a < 3; ++a) {  // one cell of margin for rounding at the segment ends
      box.lo[a] = box.lo[a] > 0 ? box.lo[a] - 1 : 0;
      box.hi[a] = std::min(box.hi[a] + 1, size - 1);
    }
  else
    for (int a = 0; a < 3; ++a) box.lo[a] = box.hi[a] = 0;
  BrickLayout layout(box);
  if (layout.cells > max_cells) return false;
  layout.build();

  // Pass 2: walk every segment, set the bits of its cells. A cell outside the box (it cannot
  // happen beyond the margin, but rounding is not proven) goes to its block's overflow list.
  HugeVector<uint64_t> bits(layout.cells / 64, 0);
  std::vector<uint64_t> block_crossed(blocks, 0);
  std::vector<std::vector<uint64_t>> overflow(blocks);
  parallel_for(exec, blocks, [&](size_t b) {
    // Locals, so that the walk keeps them in registers.
    const uint32_t* const ax = layout.axis[0].data();
    const uint32_t* const ay = layout.axis[1].data();
    const uint32_t* const az = layout.axis[2].data();
    const uint32_t nx = 8 * layout.bricks[0], ny = 8 * layout.bricks[1], nz = 8 * layout.bricks[2];
    const uint32_t lx = layout.lo[0], ly = layout.lo[1], lz = layout.lo[2];
    uint64_t* const words = bits.data();
    std::vector<uint64_t>* const spill = &overflow[b];
    auto mark = [=](int32_t x, int32_t y, int32_t z) {
      const uint32_t ux = static_cast<uint32_t>(x) - lx, uy = static_cast<uint32_t>(y) - ly,
                     uz = static_cast<uint32_t>(z) - lz;
      if ((ux >= nx) | (uy >= ny) | (uz >= nz)) [[unlikely]] {
        const uint32_t key[3] = {static_cast<uint32_t>(x), static_cast<uint32_t>(y),
                                 static_cast<uint32_t>(z)};
        spill->push_back(octree_keys::morton_encode(key));
        return;
      }
      const uint32_t idx = ax[ux] + ay[uy] + az[uz];
      const uint64_t mask = uint64_t{1} << (idx & 63);
      std::atomic_ref<uint64_t> word(words[idx >> 6]);
      if (!(word.load(std::memory_order_relaxed) & mask))
        word.fetch_or(mask, std::memory_order_relaxed);
    };
    uint64_t crossed = 0;
    for (size_t i = b * kWalkBlock, e = std::min(n, i + kWalkBlock); i < e; ++i)
      if (seg[i].walk) crossed += octree_keys::walk_segment(p, origin_of(i), seg[i], mark);
    block_crossed[b] = crossed;
  });

  const uint32_t* ax = layout.axis[0].data();
  const uint32_t* ay = layout.axis[1].data();
  const uint32_t* az = layout.axis[2].data();
  const uint32_t nx = 8 * layout.bricks[0], ny = 8 * layout.bricks[1], nz = 8 * layout.bricks[2];
  const uint32_t lx = layout.lo[0], ly = layout.lo[1], lz = layout.lo[2];
  out = RayKeys{};
  for (uint64_t c : block_crossed) out.crossed += c;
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
  for (uint64_t code : occupied) {
    uint32_t k[3];
    octree_keys::morton_decode(code, k);
    const uint32_t ux = k[0] - lx, uy = k[1] - ly, uz = k[2] - lz;
    if (ux >= nx || uy >= ny || uz >= nz) continue;
    const uint32_t idx = ax[ux] + ay[uy] + az[uz];
    bits[idx >> 6] &= ~(uint64_t{1} << (idx & 63));
  }

  // Non-empty bricks, sorted by their Morton code (= code >> 9), then their bits in order.
  const uint64_t brick_count = layout.cells / 512;
  std::vector<uint32_t> brick_pop(brick_count);
  parallel_for(exec, brick_count, [&](size_t k) {
    uint32_t c = 0;
    for (int w = 0; w < 8; ++w) c += static_cast<uint32_t>(std::popcount(bits[8 * k + w]));
    brick_pop[k] = c;
  });
  std::vector<std::pair<uint64_t, uint32_t>> order;  // (brick code, brick index)
  for (uint64_t k = 0; k < brick_count; ++k) {
    if (brick_pop[k] == 0) continue;
    const uint32_t bx = static_cast<uint32_t>(k % layout.bricks[0]);
    const uint32_t by = static_cast<uint32_t>((k / layout.bricks[0]) % layout.bricks[1]);
    const uint32_t bz = static_cast<uint32_t>(k / (uint64_t{layout.bricks[0]} * layout.bricks[1]));
    const uint32_t key[3] = {(lx >> 3) + bx, (ly >> 3) + by, (lz >> 3) + bz};
    order.emplace_back(octree_keys::morton_encode(key), static_cast<uint32_t>(k));
  }
  std::sort(order.begin(), order.end());
  std::vector<uint64_t> start(order.size() + 1, 0);
  for (size_t j = 0; j < order.size(); ++j) start[j + 1] = start[j] + brick_pop[order[j].second];
  std::vector<uint64_t> free_cells;
  reserve_huge(free_cells, start.back());
  free_cells.resize(start.back());
  parallel_for(exec, order.size(), [&](size_t j) {
    uint64_t* w = free_cells.data() + start[j];
    const uint64_t base = order[j].first << 9;
    const uint64_t* brick = bits.data() + 8ull * order[j].second;
    for (int word = 0; word < 8; ++word)
      for (uint64_t v = brick[word]; v != 0; v &= v - 1)
        *w++ = base | (static_cast<uint64_t>(word) << 6) |
               static_cast<uint64_t>(std::countr_zero(v));
  });

  std::vector<uint64_t> spilled;
  for (const auto& s : overflow) spilled.insert(spilled.end(), s.begin(), s.end());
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
  return true;
}

}  // namespace dualmap
