#pragma once
// A set of octree cells as one bit per cell of a key box (internal to kernels/octree_*.cpp).
// Cells of one scan fill a small box densely, so marking a bit replaces writing, sorting and
// deduplicating codes. Layout: bricks of 8^3 cells (the box's corner a multiple of 8), a
// brick's 512 bits in Morton order, bricks in x-fastest order; cell (x,y,z) -> bit
// ax[x] + ay[y] + az[z] with per-axis tables. Marking is atomic (any thread, any order: the set
// is the same); sorted_codes() sorts only the non-empty bricks to give the codes in order.
#include <algorithm>
#include <atomic>
#include <bit>
#include <cstdint>
#include <cstring>
#include <vector>

#include "kernels/backend.hpp"
#include "kernels/huge_pages.hpp"
#include "kernels/octree_keys_element.hpp"

namespace dualmap::cell_bitmap {

/// Inclusive key box, with the sum of the keys added (for their mean).
struct KeyBox {
  uint32_t lo[3] = {0xffffffffu, 0xffffffffu, 0xffffffffu};
  uint32_t hi[3] = {0, 0, 0};
  uint64_t sum[3] = {0, 0, 0};
  uint64_t count = 0;
  bool empty() const { return lo[0] > hi[0]; }
  void add(const uint32_t k[3]) {
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], k[a]);
      hi[a] = std::max(hi[a], k[a]);
      sum[a] += k[a];
    }
    ++count;
  }
  void add(const KeyBox& b) {
    if (b.empty()) return;
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], b.lo[a]);
      hi[a] = std::max(hi[a], b.hi[a]);
      sum[a] += b.sum[a];
    }
    count += b.count;
  }
  /// The mean key (all keys added), rounded down.
  void mean(uint64_t out[3]) const {
    for (int a = 0; a < 3; ++a) out[a] = count ? sum[a] / count : 0;
  }
  /// Grows the box by `margin` cells on every side, inside [0, size); an empty box becomes {0}.
  void pad(uint32_t margin, uint32_t size) {
    for (int a = 0; a < 3; ++a) {
      if (empty()) {
        lo[a] = hi[a] = 0;
        continue;
      }
      lo[a] = lo[a] > margin ? lo[a] - margin : 0;
      hi[a] = std::min(hi[a] + margin, size - 1);
    }
  }
};

/// The box to mark for a scan whose keys span `full`: `full` itself when it has at most
/// max_cells cells, else, on each axis longer than W cells (W^3 <= max_cells, a power of two),
/// the W cells centred at `centre`. Cells outside the chosen box are handled by the caller.
inline KeyBox choose_box(const KeyBox& full, const uint64_t centre[3], uint64_t max_cells) {
  if (full.empty()) return full;
  uint64_t cells = 1;
  for (int a = 0; a < 3; ++a) cells *= uint64_t{full.hi[a] - full.lo[a]} + 16;
  if (cells <= max_cells) return full;
  uint32_t w = 8;
  while (uint64_t{2 * w} * (2 * w) * (2 * w) <= max_cells) w *= 2;
  KeyBox box = full;
  for (int a = 0; a < 3; ++a) {
    if (full.hi[a] - full.lo[a] < w) continue;
    const uint64_t lo = centre[a] > w / 2 ? centre[a] - w / 2 : 0;
    box.lo[a] = static_cast<uint32_t>(std::clamp<uint64_t>(lo, full.lo[a], full.hi[a] - (w - 1)));
    box.hi[a] = box.lo[a] + (w - 9);  // + the brick rounding of lo: at most w cells
  }
  return box;
}

/// Cells of the box in bricks (a multiple of 512).
inline uint64_t brick_cells(const KeyBox& box) {
  uint64_t cells = 512;
  for (int a = 0; a < 3; ++a) cells *= (((box.hi[a] - (box.lo[a] & ~7u)) >> 3) + 1);
  return cells;
}

class Bitmap {
 public:
  explicit Bitmap(const KeyBox& box) {
    uint64_t stride = 512;
    for (int a = 0; a < 3; ++a) {
      lo_[a] = box.lo[a] & ~7u;
      bricks_[a] = ((box.hi[a] - lo_[a]) >> 3) + 1;
      extent_[a] = 8 * bricks_[a];
      axis_[a].resize(extent_[a]);
      for (uint32_t i = 0; i < extent_[a]; ++i)
        axis_[a][i] = static_cast<uint32_t>((i >> 3) * stride +
                                            (octree_keys::spread_bits3(i & 7) << a));
      stride *= bricks_[a];
    }
    bits_.assign(stride / 64, 0);
  }

  /// Marker for one thread: copies of the tables' addresses, so a walk keeps them in registers.
  /// Shared = true: several threads mark at once (atomic test-and-set); false: this marker is
  /// the only writer (plain read-modify-write, no locked instruction).
  template <bool Shared = true>
  struct Marker {
    const uint32_t* ax;
    const uint32_t* ay;
    const uint32_t* az;
    uint64_t* words;
    uint32_t lo[3], extent[3];
    /// Sets the bit of cell (x,y,z); false (nothing set) when the cell is outside the box.
    bool mark(uint32_t x, uint32_t y, uint32_t z) const {
      const uint32_t ux = x - lo[0], uy = y - lo[1], uz = z - lo[2];
      if ((ux >= extent[0]) | (uy >= extent[1]) | (uz >= extent[2])) [[unlikely]]
        return false;
      const uint32_t idx = ax[ux] + ay[uy] + az[uz];
      const uint64_t mask = uint64_t{1} << (idx & 63);
      if constexpr (Shared) {
        std::atomic_ref<uint64_t> word(words[idx >> 6]);
        if (!(word.load(std::memory_order_relaxed) & mask))
          word.fetch_or(mask, std::memory_order_relaxed);
      } else {
        words[idx >> 6] |= mask;
      }
      return true;
    }
  };
  template <bool Shared = true>
  Marker<Shared> marker() {
    return Marker<Shared>{axis_[0].data(), axis_[1].data(), axis_[2].data(), bits_.data(),
                  {lo_[0], lo_[1], lo_[2]}, {extent_[0], extent_[1], extent_[2]}};
  }

  /// Clears the bit of a cell given by its Morton code (no effect outside the box). Serial.
  void clear_code(uint64_t code) {
    uint32_t k[3];
    octree_keys::morton_decode(code, k);
    const uint32_t ux = k[0] - lo_[0], uy = k[1] - lo_[1], uz = k[2] - lo_[2];
    if ((ux >= extent_[0]) | (uy >= extent_[1]) | (uz >= extent_[2])) return;
    const uint32_t idx = axis_[0][ux] + axis_[1][uy] + axis_[2][uz];
    bits_[idx >> 6] &= ~(uint64_t{1} << (idx & 63));
  }

  /// The box the bitmap covers: lo(a) (a multiple of 8) .. lo(a) + extent(a) - 1 on axis a.
  uint32_t lo(int a) const { return lo_[a]; }
  uint32_t extent(int a) const { return extent_[a]; }

  /// Sets the bit of every cell whose byte is non-zero in `bytes`, one byte per cell of this
  /// bitmap's box in x-fastest order (index ux + extent(0) * (uy + extent(1) * uz), the layout of
  /// ByteMap). Each run of 8 x-cells of a brick becomes its 8 bits by a multiply and a table.
  void or_bytes(const Exec& exec, const uint8_t* bytes) {
    // Brick-local Morton position of x = 0..3 (bits 0, 1, 8, 9 of spread3 (x)); x = 4..7 add 64,
    // which is the next word (bit 6 of a position comes only from x).
    static constexpr uint16_t kSpread4[16] = {0x000, 0x001, 0x002, 0x003, 0x100, 0x101, 0x102,
                                              0x103, 0x200, 0x201, 0x202, 0x203, 0x300, 0x301,
                                              0x302, 0x303};
    const uint64_t row = extent_[0], plane = uint64_t{extent_[0]} * extent_[1];
    const uint64_t bricks_xy = uint64_t{bricks_[0]} * bricks_[1];
    parallel_for(exec, bricks_[2], [&](size_t bz) {  // brick layers own disjoint words
      for (uint32_t z = 0; z < 8; ++z)
        for (uint32_t y = 0; y < extent_[1]; ++y) {
          const uint8_t* line = bytes + (8 * bz + z) * plane + y * row;
          const uint32_t base = static_cast<uint32_t>(
              (octree_keys::spread_bits3(y & 7) << 1) | (octree_keys::spread_bits3(z) << 2));
          uint64_t* brick_words = bits_.data() + 8 * (bz * bricks_xy + uint64_t{y >> 3} * bricks_[0]);
          for (uint32_t bx = 0; bx < bricks_[0]; ++bx) {
            uint64_t v;
            std::memcpy(&v, line + 8 * bx, 8);
            if (v == 0) continue;
            v = ((v & 0x0101010101010101ull) * 0x0102040810204080ull) >> 56;  // bit i = byte i
            uint64_t* w = brick_words + 8 * bx + (base >> 6);
            w[0] |= static_cast<uint64_t>(kSpread4[v & 15]) << (base & 63);
            w[1] |= static_cast<uint64_t>(kSpread4[v >> 4]) << (base & 63);
          }
        }
    });
  }

  /// Morton codes of the set cells, ascending.
  std::vector<uint64_t> sorted_codes(const Exec& exec) const {
    const uint64_t count = bits_.size() / 8;
    std::vector<uint32_t> pop(count);
    parallel_for(exec, count, [&](size_t k) {
      uint32_t c = 0;
      for (int w = 0; w < 8; ++w) c += static_cast<uint32_t>(std::popcount(bits_[8 * k + w]));
      pop[k] = c;
    });
    std::vector<std::pair<uint64_t, uint32_t>> order;  // (brick code = cell code >> 9, brick)
    for (uint64_t k = 0; k < count; ++k) {
      if (pop[k] == 0) continue;
      const uint64_t bx = k % bricks_[0], by = (k / bricks_[0]) % bricks_[1],
                     bz = k / (uint64_t{bricks_[0]} * bricks_[1]);
      const uint32_t key[3] = {(lo_[0] >> 3) + static_cast<uint32_t>(bx),
                               (lo_[1] >> 3) + static_cast<uint32_t>(by),
                               (lo_[2] >> 3) + static_cast<uint32_t>(bz)};
      order.emplace_back(octree_keys::morton_encode(key), static_cast<uint32_t>(k));
    }
    std::sort(order.begin(), order.end());
    std::vector<uint64_t> start(order.size() + 1, 0);
    for (size_t j = 0; j < order.size(); ++j) start[j + 1] = start[j] + pop[order[j].second];
    std::vector<uint64_t> codes;
    reserve_huge(codes, start.back());
    codes.resize(start.back());
    parallel_for(exec, order.size(), [&](size_t j) {
      uint64_t* w = codes.data() + start[j];
      const uint64_t base = order[j].first << 9;
      const uint64_t* brick = bits_.data() + 8ull * order[j].second;
      for (int word = 0; word < 8; ++word)
        for (uint64_t v = brick[word]; v != 0; v &= v - 1)
          *w++ = base | (static_cast<uint64_t>(word) << 6) |
                 static_cast<uint64_t>(std::countr_zero(v));
    });
    return codes;
  }

 private:
  uint32_t lo_[3], bricks_[3], extent_[3];
  std::vector<uint32_t> axis_[3];
  HugeVector<uint64_t> bits_;
};

/// A cell set as one byte per cell (0 or 1) of a Bitmap's box, x fastest: a ray walk moves the
/// index by a constant stride per axis step, so the vectorized walk
/// (kernels/octree_ray_walk_simd.hpp) keeps the index in a register and marks a cell with one
/// store. Bitmap::or_bytes turns it into bits.
class ByteMap {
 public:
  explicit ByteMap(const Bitmap& layout) {
    uint64_t cells = 1;
    for (int a = 0; a < 3; ++a) {
      lo_[a] = layout.lo(a);
      extent_[a] = layout.extent(a);
      stride_[a] = static_cast<int64_t>(cells);
      cells *= extent_[a];
    }
    bytes_.assign(cells, 0);
  }
  uint8_t* data() { return bytes_.data(); }
  const uint8_t* data() const { return bytes_.data(); }
  uint32_t lo(int a) const { return lo_[a]; }
  uint32_t extent(int a) const { return extent_[a]; }
  int64_t stride(int a) const { return stride_[a]; }

 private:
  uint32_t lo_[3], extent_[3];
  int64_t stride_[3];
  HugeVector<uint8_t> bytes_;
};

}  // namespace dualmap::cell_bitmap
