#include "host/octree/octree.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

#include "host/core/error.hpp"

namespace dualmap {

namespace {

int16_t to_fixed(double log_odds) {
  const double v = std::round(log_odds * kLogOddsScale);
  return static_cast<int16_t>(std::clamp(v, -32767.0, 32767.0));
}

double logit(double p) { return std::log(p / (1.0 - p)); }

void check_probability(double p, const char* what) {
  if (!(p > 0.0 && p < 1.0))
    throw Error("octree", std::string(what) + " must be a probability in (0, 1)");
}

}  // namespace

Octree::Octree(const OctreeGrid& grid, const OccupancyModel& model)
    : grid_(grid), model_(model), params_(make_key_params(grid)) {
  check_probability(model.prob_hit, "prob_hit");
  check_probability(model.prob_miss, "prob_miss");
  check_probability(model.clamp_min, "clamp_min");
  check_probability(model.clamp_max, "clamp_max");
  if (!(model.clamp_min < model.clamp_max))
    throw Error("octree", "clamp_min must be below clamp_max");
  hit_ = to_fixed(logit(model.prob_hit));
  miss_ = to_fixed(logit(model.prob_miss));
  clamp_min_ = to_fixed(logit(model.clamp_min));
  clamp_max_ = to_fixed(logit(model.clamp_max));
}

uint32_t Octree::new_node() {
  Node n;
  std::fill(std::begin(n.child), std::end(n.child), kNone);
  nodes_.push_back(n);
  return static_cast<uint32_t>(nodes_.size() - 1);
}

uint32_t Octree::find_code(uint64_t code) const {
  if (index_.empty()) return find_code_descent(code);
  const uint64_t prefix = code >> (3 * kIndexedLevels);
  const size_t mask = index_.size() - 1;
  uint32_t node;
  for (size_t h = index_slot(prefix);; h = (h + 1) & mask) {
    const IndexSlot& slot = index_[h];
    if (slot.prefix == prefix) {
      node = slot.node;
      break;
    }
    if (slot.prefix == octree_keys::kNoKey) return kNone;
  }
  for (int b = kIndexedLevels - 1; b > 0; --b) {
    node = nodes_[node].child[(code >> (3 * b)) & 7];
    if (node == kNone) return kNone;
  }
  return nodes_[node].child[code & 7];
}

void Octree::index_insert(uint64_t prefix, uint32_t node) {
  if (2 * (index_count_ + 1) > index_.size()) {  // grow: load factor at most 1/2
    HugeVector<IndexSlot> old;
    old.swap(index_);
    const size_t size = std::max<size_t>(64, 2 * old.size());
    index_.assign(size, IndexSlot{octree_keys::kNoKey, kNone, 0});
    index_shift_ = 64 - std::countr_zero(size);
    index_count_ = 0;
    for (const IndexSlot& s : old)
      if (s.prefix != octree_keys::kNoKey) index_insert(s.prefix, s.node);
  }
  const size_t mask = index_.size() - 1;
  size_t h = index_slot(prefix);
  while (index_[h].prefix != octree_keys::kNoKey) h = (h + 1) & mask;
  index_[h] = IndexSlot{prefix, node, 0};
  ++index_count_;
}

uint32_t Octree::find_code_descent(uint64_t code) const {
  if (nodes_.empty()) return kNone;
  uint32_t node = 0;
  for (int b = grid_.depth - 1; b > 0; --b) {  // levels 0 .. L-2: inner children
    node = nodes_[node].child[(code >> (3 * b)) & 7];
    if (node == kNone) return kNone;
  }
  return nodes_[node].child[code & 7];  // level L-1: the leaf (the L-th step)
}

uint32_t Octree::find(uint32_t i, uint32_t j, uint32_t k) const {
  const uint32_t size = 2u * params_.half_size;
  if (i >= size || j >= size || k >= size) return kNone;
  const uint32_t key[3] = {i, j, k};
  return find_code(octree_keys::morton_encode(key));
}

uint32_t Octree::find_point(float x, float y, float z) const {
  const float p[3] = {x, y, z};
  const uint64_t code = octree_keys::point_code(params_, p);
  return code == octree_keys::kNoKey ? kNone : find_code(code);
}

uint32_t Octree::insert_code(uint64_t code) {
  const int L = grid_.depth;
  if (nodes_.empty()) {
    new_node();
    if (L - kIndexedLevels == 0) index_insert(0, 0);  // the root is the indexed level
    path_[0] = 0;
    last_code_ = octree_keys::kNoKey;
  }
  // Reuse the path of the previous code down to the first level where the codes differ.
  int level = 0;
  if (last_code_ != octree_keys::kNoKey) {
    const uint64_t diff = code ^ last_code_;
    if (diff == 0) return nodes_[path_[L - 1]].child[code & 7];
    const int top_triple = (63 - std::countl_zero(diff)) / 3;  // 0 = leaf level bits
    level = L - 1 - top_triple;
  }
  uint32_t node = path_[level];
  for (int l = level; l < L - 1; ++l) {
    const int c = static_cast<int>((code >> (3 * (L - 1 - l))) & 7);
    uint32_t ch = nodes_[node].child[c];
    if (ch == kNone) {
      ch = new_node();
      nodes_[node].child[c] = ch;
      if (l + 1 == L - kIndexedLevels) index_insert(code >> (3 * kIndexedLevels), ch);
    }
    node = ch;
    path_[l + 1] = node;
  }
  uint32_t& slot = nodes_[node].child[code & 7];
  if (slot == kNone) {
    slot = static_cast<uint32_t>(leaves_.size());
    leaves_.push_back(OctreeLeaf{});
  }
  last_code_ = code;
  return slot;
}

void Octree::insert_sorted(const std::vector<uint64_t>& codes, std::vector<uint32_t>* leaves_out) {
  if (leaves_out) leaves_out->resize(codes.size());
  for (size_t i = 0; i < codes.size(); ++i) {
    const uint32_t leaf = insert_code(codes[i]);
    if (leaves_out) (*leaves_out)[i] = leaf;
  }
}

void Octree::update(uint32_t leaf, int16_t step) {
  OctreeLeaf& l = leaves_[leaf];
  const int v = std::clamp(static_cast<int>(l.log_odds) + step, static_cast<int>(clamp_min_),
                           static_cast<int>(clamp_max_));
  l.log_odds = static_cast<int16_t>(v);
  if (l.updates < 0xffff) ++l.updates;
}

void Octree::reserve_for(size_t cells) {
  auto grow = [](auto& pool, size_t need) {
    if (need > pool.capacity()) pool.reserve(std::max(need, 2 * pool.capacity()));
  };
  grow(leaves_, leaves_.size() + cells);
  grow(nodes_, nodes_.size() + cells / 4 + 64);  // a guess; push_back grows past it
}

void Octree::apply_scan(const std::vector<uint64_t>& hits, const std::vector<uint64_t>& misses) {
  reserve_for(hits.size() + misses.size());
  // One merged pass in Morton order (consecutive codes share most of their path). A code in
  // both lists gets the hit only (OctoMap: occupied wins, one update per cell per scan).
  size_t i = 0, j = 0;
  while (i < hits.size() || j < misses.size()) {
    if (j == misses.size() || (i < hits.size() && hits[i] <= misses[j])) {
      const uint64_t c = hits[i++];
      if (j < misses.size() && misses[j] == c) ++j;
      update(insert_code(c), hit_);
    } else {
      update(insert_code(misses[j++]), miss_);
    }
  }
}

void Octree::add_segment(uint32_t leaf, uint32_t segment_id) {
  payload_.push_back(PayloadEntry{segment_id & 0x7fffffffu, leaves_[leaf].payload});
  leaves_[leaf].payload = static_cast<uint32_t>(payload_.size());
}

void Octree::add_point(uint32_t leaf, uint32_t point_index) {
  payload_.push_back(PayloadEntry{0x80000000u | (point_index & 0x7fffffffu), leaves_[leaf].payload});
  leaves_[leaf].payload = static_cast<uint32_t>(payload_.size());
}

std::vector<uint32_t> Octree::segments(uint32_t leaf) const {
  std::vector<uint32_t> out;
  for_each_payload(leaf, [&](bool seg, uint32_t v) {
    if (seg && std::find(out.begin(), out.end(), v) == out.end()) out.push_back(v);
  });
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<uint32_t> Octree::points(uint32_t leaf) const {
  std::vector<uint32_t> out;
  for_each_payload(leaf, [&](bool seg, uint32_t v) {
    if (!seg) out.push_back(v);
  });
  std::sort(out.begin(), out.end());
  return out;
}

double Octree::probability(uint32_t leaf) const {
  return 1.0 - 1.0 / (1.0 + std::exp(log_odds(leaf)));
}

size_t Octree::occupied_count() const {
  size_t n = 0;
  for (const auto& l : leaves_) n += l.log_odds >= 0;
  return n;
}

size_t Octree::memory_bytes() const {
  return sizeof(*this) + nodes_.size() * sizeof(Node) + leaves_.size() * sizeof(OctreeLeaf) +
         payload_.size() * sizeof(PayloadEntry) + index_.size() * sizeof(IndexSlot);
}

}  // namespace dualmap
