#pragma once
// The occupancy octree of the dual map (Przybylski & Putz §5): fixed depth L, a cube of side
// 2^L * resolution centred at the world origin (liboctomap's cells, kernels/octree_keys.hpp);
// children addressed by the key bits of (i,j,k) at each level, so find() takes exactly L steps;
// nodes exist only on paths to non-empty cells, in a compact pool with 32-bit child indices.
// Leaves (all at level L) hold the occupancy as fixed-point log-odds (OctoMap's model) and a
// payload list: ids of plane segments and indices of non-planar points that fall in the cell.
#include <cstdint>
#include <vector>

#include "kernels/huge_pages.hpp"
#include "kernels/octree_keys.hpp"

namespace dualmap {

/// OctoMap's sensor model (OccupancyOcTreeBase defaults). Probabilities in (0, 1).
struct OccupancyModel {
  double prob_hit = 0.7;
  double prob_miss = 0.4;
  double clamp_min = 0.1192;  ///< OctoMap's default (the issue rounds it to 0.12)
  double clamp_max = 0.971;   ///< OctoMap's default (the issue rounds it to 0.97)
};

/// Log-odds are stored as int16 in units of 1/kLogOddsScale.
inline constexpr int kLogOddsScale = 4096;

/// A leaf: 8 bytes.
struct OctreeLeaf {
  int16_t log_odds = 0;      ///< occupied when >= 0 (OctoMap's threshold 0.5)
  uint16_t updates = 0;      ///< occupancy updates applied (saturates)
  uint32_t payload = 0;      ///< head of the payload list + 1 (0 = empty)
};

class Octree {
 public:
  static constexpr uint32_t kNone = 0xffffffffu;

  /// Throws dualmap::Error("octree", ...) for an invalid grid (see make_key_params).
  explicit Octree(const OctreeGrid& grid = {}, const OccupancyModel& model = {});

  const OctreeGrid& grid() const { return grid_; }
  int depth() const { return grid_.depth; }

  /// Leaf index of cell (i,j,k) (keys in [0, 2^L)), kNone when absent or out of range.
  /// At most L child lookups (see find_code).
  uint32_t find(uint32_t i, uint32_t j, uint32_t k) const;
  /// Leaf of the cell holding a point (metres, map frame); kNone when absent or outside.
  uint32_t find_point(float x, float y, float z) const;
  /// Leaf of a Morton code (kernels/octree_keys_element.hpp), kNone when absent (or not a code
  /// of this depth). For L > kIndexedLevels the node kIndexedLevels above the leaves is taken
  /// from the level index (one hash probe on the code's prefix), then kIndexedLevels child
  /// lookups; the same result as find_code_descent.
  uint32_t find_code(uint64_t code) const;
  /// The paper's access: exactly L child lookups from the root.
  uint32_t find_code_descent(uint64_t code) const;

  /// Levels below the level index (its nodes cover 2^kIndexedLevels cells per axis).
  static constexpr int kIndexedLevels = 4;

  /// Leaf of `code`, creating the path to it when missing.
  uint32_t insert_code(uint64_t code);
  /// Inserts sorted codes (any order works; sorted shares path prefixes) and writes each one's
  /// leaf to leaves_out (may be null).
  void insert_sorted(const std::vector<uint64_t>& codes, std::vector<uint32_t>* leaves_out);

  /// One scan's occupancy update: every hit cell gets one clamped hit, then every miss cell one
  /// clamped miss. Both sorted unique; a code in both is treated as a hit only (OctoMap's rule).
  void apply_scan(const std::vector<uint64_t>& hits, const std::vector<uint64_t>& misses);

  /// Payload: plane segment ids and non-planar point indices (31 bits each).
  void add_segment(uint32_t leaf, uint32_t segment_id);
  void add_point(uint32_t leaf, uint32_t point_index);
  /// Calls f(is_segment, value) for each payload entry of a leaf, newest first.
  template <class F>
  void for_each_payload(uint32_t leaf, F&& f) const {
    for (uint32_t e = leaves_[leaf].payload; e != 0; e = payload_[e - 1].next)
      f((payload_[e - 1].value >> 31) == 0, payload_[e - 1].value & 0x7fffffffu);
  }
  std::vector<uint32_t> segments(uint32_t leaf) const;
  std::vector<uint32_t> points(uint32_t leaf) const;

  const OctreeLeaf& leaf(uint32_t i) const { return leaves_[i]; }
  bool occupied(uint32_t leaf) const { return leaves_[leaf].log_odds >= 0; }
  double log_odds(uint32_t leaf) const {
    return static_cast<double>(leaves_[leaf].log_odds) / kLogOddsScale;
  }
  double probability(uint32_t leaf) const;

  /// Calls f(code, leaf) for every leaf in Morton (depth-first, OctoMap child) order.
  template <class F>
  void for_each_leaf(F&& f) const {
    if (!leaves_.empty()) visit(0, 0, 0, f, nullptr, nullptr);
  }
  /// Same, only leaves with lo[a] <= key[a] <= hi[a] on every axis (subtrees outside skipped).
  template <class F>
  void for_each_leaf_in_box(const uint32_t lo[3], const uint32_t hi[3], F&& f) const {
    if (!leaves_.empty()) visit(0, 0, 0, f, lo, hi);
  }
  /// Calls f(code_prefix, node) for every inner node at `level` (0 = root .. L-1); the prefix
  /// holds the node's 3*level Morton bits, lowest bits the deepest.
  template <class F>
  void for_each_node_at_level(int level, F&& f) const {
    if (!nodes_.empty()) visit_level(0, 0, 0, level, f);
  }

  size_t inner_node_count() const { return nodes_.size(); }
  size_t leaf_count() const { return leaves_.size(); }
  size_t occupied_count() const;
  /// Bytes of the nodes, leaves and payload entries in use (the pools may hold spare capacity).
  size_t memory_bytes() const;
  /// Child slot of an inner node (node index at levels < L-1, leaf index at level L-1).
  uint32_t child(uint32_t node, int c) const { return nodes_[node].child[c]; }

  const OccupancyModel& model() const { return model_; }
  int16_t hit_step() const { return hit_; }
  int16_t miss_step() const { return miss_; }

 private:
  struct Node {
    uint32_t child[8];
  };
  struct PayloadEntry {
    uint32_t value;  ///< bit 31: 0 segment id, 1 point index
    uint32_t next;   ///< next entry + 1, 0 = end
  };

  void update(uint32_t leaf, int16_t step);
  uint32_t new_node();
  void index_insert(uint64_t prefix, uint32_t node);
  size_t index_slot(uint64_t prefix) const {
    return static_cast<size_t>((prefix * 0x9e3779b97f4a7c15ull) >> index_shift_);
  }
  /// Grows the pools' capacity (geometrically) for up to `cells` new leaves.
  void reserve_for(size_t cells);

  template <class F>
  void visit(uint32_t node, int level, uint64_t prefix, F& f, const uint32_t* lo,
             const uint32_t* hi) const {
    for (int c = 0; c < 8; ++c) {
      const uint32_t ch = nodes_[node].child[c];
      if (ch == kNone) continue;
      const uint64_t p = (prefix << 3) | static_cast<uint64_t>(c);
      if (lo) {  // prune by the child's key range on each axis
        const int shift = grid_.depth - 1 - level;
        bool inside = true;
        for (int a = 0; a < 3 && inside; ++a) {
          const uint32_t base = octree_keys::compact_bits3(p >> a) << shift;
          const uint32_t top = base + ((1u << shift) - 1);
          inside = top >= lo[a] && base <= hi[a];
        }
        if (!inside) continue;
      }
      if (level == grid_.depth - 1) f(p, ch);
      else visit(ch, level + 1, p, f, lo, hi);
    }
  }
  template <class F>
  void visit_level(uint32_t node, int level, uint64_t prefix, int target, F& f) const {
    if (level == target) {
      f(prefix, node);
      return;
    }
    if (level >= grid_.depth - 1) return;
    for (int c = 0; c < 8; ++c) {
      const uint32_t ch = nodes_[node].child[c];
      if (ch != kNone) visit_level(ch, level + 1, (prefix << 3) | static_cast<uint64_t>(c), target, f);
    }
  }

  OctreeGrid grid_;
  OccupancyModel model_;
  octree_keys::OctreeKeyParams params_;
  int16_t hit_, miss_, clamp_min_, clamp_max_;
  HugeVector<Node> nodes_;
  HugeVector<OctreeLeaf> leaves_;
  HugeVector<PayloadEntry> payload_;
  // Level index: the nodes at level L - kIndexedLevels by their Morton prefix (code >> 3 *
  // kIndexedLevels), open addressing with linear probing, empty slots have prefix kNoKey.
  struct IndexSlot {
    uint64_t prefix;
    uint32_t node;
    uint32_t unused;
  };
  HugeVector<IndexSlot> index_;
  size_t index_count_ = 0;
  int index_shift_ = 64;
  // insert_code's path cache: the nodes of the last inserted code's path.
  uint64_t last_code_ = octree_keys::kNoKey;
  uint32_t path_[17] = {};
};

}  // namespace dualmap
