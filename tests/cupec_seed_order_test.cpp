// seed_order (Alg. 1 line 5's seed permutation) against the loop it replaced, kept here as the
// reference: the usable vertices collected in ascending order, then Fisher-Yates from the back
// with SplitMix64::below one draw at a time. Same permutation, so the same seeds and labels.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <utility>
#include <vector>

#include "host/seg/cupec/seed_order.hpp"

namespace dualmap::cupec {
namespace {

std::vector<int32_t> reference_order(const std::vector<uint8_t>& usable, uint64_t seed) {
  std::vector<int32_t> order;
  for (size_t v = 0; v < usable.size(); ++v)
    if (usable[v]) order.push_back(static_cast<int32_t>(v));
  SplitMix64 rng{seed};
  for (size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng.below(i)]);
  return order;
}

/// usable with about `share` of the vertices set, in runs (as scans have), from its own generator.
std::vector<uint8_t> make_usable(size_t n, double share, uint64_t gen_seed) {
  std::vector<uint8_t> usable(n);
  SplitMix64 g{gen_seed};
  uint8_t cur = 1;
  for (size_t v = 0; v < n; ++v) {
    if (g.below(1000) < 20) cur = g.below(1000) < share * 1000 ? 1 : 0;
    usable[v] = cur;
  }
  return usable;
}

TEST(CupecSeedOrder, EqualsTheOneDrawAtATimeLoop) {
  std::vector<int32_t> order = {7, 7, 7};  // stale contents must not matter
  std::vector<uint32_t> draws;
  for (size_t n : {0u, 1u, 2u, 3u, 5u, 16u, 17u, 100u, 1000u, 65341u, 307200u}) {
    for (double share : {0.0, 0.5, 0.9, 1.0}) {
      for (uint64_t seed : {0ull, 1ull, 7ull, 0xFFFFFFFFFFFFFFFFull, 0x9E3779B97F4A7C15ull}) {
        std::vector<uint8_t> usable = share == 1.0 ? std::vector<uint8_t>(n, 1) : make_usable(n, share, seed + n);
        if (share == 0.5 && n > 0) usable[n - 1] = 2;  // any nonzero byte counts as usable
        seed_order(usable.data(), n, seed, order, draws);
        ASSERT_EQ(order, reference_order(usable, seed)) << "n " << n << " share " << share << " seed " << seed;
      }
    }
  }
}

TEST(CupecSeedOrder, IsAPermutationOfTheUsableVertices) {
  std::vector<uint8_t> usable = make_usable(5000, 0.7, 3);
  std::vector<int32_t> order;
  std::vector<uint32_t> draws;
  seed_order(usable.data(), usable.size(), 42, order, draws);
  std::vector<int32_t> sorted = order, expected;
  std::sort(sorted.begin(), sorted.end());
  for (size_t v = 0; v < usable.size(); ++v)
    if (usable[v]) expected.push_back(static_cast<int32_t>(v));
  EXPECT_EQ(sorted, expected);
  EXPECT_FALSE(std::is_sorted(order.begin(), order.end()));  // shuffled, not left in place
  std::vector<int32_t> again;
  seed_order(usable.data(), usable.size(), 43, again, draws);
  EXPECT_NE(order, again);  // the seed changes the order
}

}  // namespace
}  // namespace dualmap::cupec
