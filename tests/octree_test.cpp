// host/octree: find in L steps vs a brute-force map, node count == distinct prefixes, iteration
// (all, box, level), payload, clamped occupancy, the same tree on every back-end and thread count.
#include <gtest/gtest.h>

#include <map>
#include <random>
#include <set>
#include <sstream>

#include "host/core/error.hpp"
#include "host/octree/bt_writer.hpp"
#include "host/octree/insert.hpp"
#include "host/octree/octree.hpp"
#include "tests/octree_room.hpp"

namespace dualmap {
namespace {

uint64_t code_of(uint32_t i, uint32_t j, uint32_t k) {
  const uint32_t key[3] = {i, j, k};
  return octree_keys::morton_encode(key);
}

TEST(Octree, FindMatchesBruteForceMapAndNodesAreDistinctPrefixes) {
  for (int depth : {1, 4, 5, 16}) {  // 4: the root is the indexed level
    Octree tree(OctreeGrid{0.1, depth});
    std::mt19937 rng(static_cast<unsigned>(depth));
    const uint32_t size = 1u << depth;
    std::map<uint64_t, uint32_t> brute;  // code -> leaf
    for (int n = 0; n < 3000; ++n) {
      // Clustered keys so that prefixes are shared.
      const uint32_t base = rng() % size;
      const uint32_t i = (base + rng() % 7) % size, j = rng() % std::min(size, 40u), k = rng() % size;
      const uint64_t c = code_of(i, j, k);
      const uint32_t leaf = tree.insert_code(c);
      auto [it, fresh] = brute.emplace(c, leaf);
      ASSERT_EQ(it->second, leaf);
      if (fresh) tree.add_point(leaf, static_cast<uint32_t>(n));
    }
    ASSERT_EQ(tree.leaf_count(), brute.size());
    // Inner nodes == distinct prefixes of 0 .. L-1 key triples (root = the empty prefix).
    std::set<std::pair<int, uint64_t>> prefixes;
    for (const auto& [c, leaf] : brute)
      for (int level = 0; level < depth; ++level) prefixes.emplace(level, c >> (3 * (depth - level)));
    EXPECT_EQ(tree.inner_node_count(), prefixes.size()) << "depth " << depth;
    // Random lookups: present and absent.
    for (int n = 0; n < 20000; ++n) {
      const uint32_t i = rng() % size, j = rng() % std::min(size, 40u), k = rng() % size;
      const auto it = brute.find(code_of(i, j, k));
      const uint32_t expect = it == brute.end() ? Octree::kNone : it->second;
      EXPECT_EQ(tree.find(i, j, k), expect);
      EXPECT_EQ(tree.find_code_descent(code_of(i, j, k)), expect);  // L steps from the root
    }
    EXPECT_EQ(tree.find(size, 0, 0), Octree::kNone);
    // Iteration visits every leaf once, in Morton order.
    std::vector<uint64_t> seen;
    tree.for_each_leaf([&](uint64_t c, uint32_t leaf) {
      EXPECT_EQ(brute.at(c), leaf);
      seen.push_back(c);
    });
    ASSERT_EQ(seen.size(), brute.size());
    EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
    // Level iteration: node count per level == distinct prefixes at that level.
    for (int level = 0; level < depth; ++level) {
      size_t count = 0, expect = 0;
      tree.for_each_node_at_level(level, [&](uint64_t prefix, uint32_t) {
        ++count;
        EXPECT_TRUE(prefixes.count({level, prefix}));
      });
      for (const auto& p : prefixes) expect += p.first == level;
      EXPECT_EQ(count, expect);
    }
    // Box iteration vs filtering all leaves.
    const uint32_t lo[3] = {size / 4, 0, size / 3}, hi[3] = {size / 2, 20, size - 1};
    std::set<uint64_t> in_box, expect_box;
    tree.for_each_leaf_in_box(lo, hi, [&](uint64_t c, uint32_t) { in_box.insert(c); });
    for (const auto& [c, leaf] : brute) {
      uint32_t key[3];
      octree_keys::morton_decode(c, key);
      bool inside = true;
      for (int a = 0; a < 3; ++a) inside = inside && key[a] >= lo[a] && key[a] <= hi[a];
      if (inside) expect_box.insert(c);
    }
    EXPECT_EQ(in_box, expect_box);
  }
}

TEST(Octree, FindByPointUsesOctoMapCells) {
  Octree tree(OctreeGrid{0.05, 16});
  const uint32_t leaf = tree.insert_code(code_of(32768 + 20, 32768 - 1, 32768));
  EXPECT_EQ(tree.find_point(1.01f, -0.01f, 0.0f), leaf);
  EXPECT_EQ(tree.find_point(0.99f, -0.01f, 0.0f), Octree::kNone);
  EXPECT_EQ(tree.find_point(1e7f, 0.0f, 0.0f), Octree::kNone);
}

TEST(Octree, PayloadHoldsSegmentsAndPoints) {
  Octree tree(OctreeGrid{0.05, 8});
  const uint32_t a = tree.insert_code(code_of(1, 2, 3));
  tree.add_segment(a, 7);
  tree.add_point(a, 100);
  tree.add_segment(a, 7);
  tree.add_segment(a, 2);
  EXPECT_EQ(tree.segments(a), (std::vector<uint32_t>{2, 7}));
  EXPECT_EQ(tree.points(a), (std::vector<uint32_t>{100}));
}

TEST(Octree, OccupancyIsClampedFixedPointLogOddsWithOctoMapDefaults) {
  Octree tree(OctreeGrid{0.05, 8});
  const std::vector<uint64_t> cell = {code_of(3, 3, 3)};
  tree.apply_scan(cell, {});
  const uint32_t leaf = tree.find(3, 3, 3);
  EXPECT_NEAR(tree.probability(leaf), 0.7, 1e-3);
  EXPECT_TRUE(tree.occupied(leaf));
  for (int s = 0; s < 10; ++s) tree.apply_scan(cell, {});
  EXPECT_NEAR(tree.probability(leaf), 0.971, 1e-3);  // clamped
  for (int s = 0; s < 30; ++s) tree.apply_scan({}, cell);
  EXPECT_NEAR(tree.probability(leaf), 0.1192, 1e-3);
  EXPECT_FALSE(tree.occupied(leaf));
  // A cell both hit and missed in one scan takes the hit only.
  const uint32_t before = static_cast<uint32_t>(tree.leaf(leaf).log_odds);
  tree.apply_scan(cell, cell);
  EXPECT_EQ(tree.leaf(leaf).log_odds, static_cast<int16_t>(before) + tree.hit_step());
  EXPECT_THROW(Octree(OctreeGrid{0.05, 8}, OccupancyModel{1.2, 0.4, 0.12, 0.97}), Error);
}

TEST(Octree, InsertReportsOutsidePoints) {
  Octree tree(OctreeGrid{0.05, 8});  // cube of 12.8 m
  const std::vector<float> xyz = {0.1f, 0.1f, 0.1f, 7.0f, 0.0f, 0.0f, NAN, 0, 0, 0.12f, 0.1f, 0.1f};
  const InsertStats s = insert_points(Exec{Backend::Tbb, 2}, tree, xyz.data(), 4);
  EXPECT_EQ(s.hits, 1u);
  EXPECT_EQ(s.outside, 1u);
  EXPECT_EQ(s.invalid, 1u);
  EXPECT_EQ(tree.leaf_count(), 1u);
}

std::string tree_fingerprint(const Octree& tree) {
  std::ostringstream out;
  tree.for_each_leaf([&](uint64_t c, uint32_t leaf) {
    out << c << ':' << tree.leaf(leaf).log_odds << ',';
  });
  std::ostringstream bt;
  write_bt(bt, tree);
  return out.str() + bt.str();
}

TEST(Octree, SameTreeOnEveryBackendAndThreadCount) {
  const double o1[3] = {0.2, -0.3, 1.1}, o2[3] = {-1.0, 1.0, 1.5};
  const auto scan1 = test::room_scan(31, 61, o1), scan2 = test::room_scan(31, 61, o2);
  std::string reference;
  for (Backend b : {Backend::Serial, Backend::Tbb, Backend::OpenMP})
    for (int threads : {1, 2}) {
      Octree tree(OctreeGrid{0.05, 16});
      Rays rays;
      rays.ends = scan1.data();
      rays.count = scan1.size() / 3;
      std::copy(o1, o1 + 3, rays.origin);
      const Exec exec{b, threads};
      insert_rays(exec, tree, rays, 8.0);
      rays.ends = scan2.data();
      std::copy(o2, o2 + 3, rays.origin);
      insert_rays(exec, tree, rays, 8.0);
      insert_points(exec, tree, scan1.data(), scan1.size() / 3);
      const std::string f = tree_fingerprint(tree);
      if (reference.empty()) reference = f;
      EXPECT_EQ(f, reference) << backend_name(b) << " x" << threads;
    }
}

}  // namespace
}  // namespace dualmap
