// The row blocks every grid kernel runs over (kernels/grid_loop.hpp): they cover each row once,
// in order, and on a parallel back-end they are a multiple of the thread count (balanced), of
// ~16k points or more, at most 4 per thread.
#include <gtest/gtest.h>

#include <algorithm>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "kernels/grid_loop.hpp"

namespace dualmap {
namespace {

std::vector<std::pair<int, int>> blocks_of(const Exec& e, int rows, int cols) {
  std::vector<std::pair<int, int>> got;
  std::mutex m;
  detail::for_each_row_block(e, rows, cols, [&](int r0, int r1) {
    std::lock_guard<std::mutex> lock(m);
    got.emplace_back(r0, r1);
  });
  std::sort(got.begin(), got.end());
  return got;
}

TEST(GridLoop, BlocksCoverEveryRowOnceAndBalanceTheThreads) {
  const int sizes[][2] = {{181, 361}, {226, 360}, {480, 640}, {1024, 2048}, {1, 50},
                          {50, 1},    {7, 3},     {3, 20000}, {100, 100}};
  for (const Backend b : {Backend::Serial, Backend::Tbb, Backend::OpenMP})
    for (const int threads : {1, 2, 3}) {
      const Exec e{b, threads};
      for (const auto& rc : sizes) {
        SCOPED_TRACE(std::string(backend_name(b)) + " " + std::to_string(threads) + " threads " +
                     std::to_string(rc[0]) + "x" + std::to_string(rc[1]));
        const auto got = blocks_of(e, rc[0], rc[1]);
        ASSERT_FALSE(got.empty());
        int next = 0;
        for (const auto& [r0, r1] : got) {
          EXPECT_EQ(r0, next);
          EXPECT_LT(r0, r1);
          next = r1;
        }
        EXPECT_EQ(next, rc[0]);
        const int n = static_cast<int>(got.size());
        if (b == Backend::Serial || threads == 1) {
          EXPECT_EQ(n, 1);
          continue;
        }
        EXPECT_LE(n, 4 * threads);
        if (n >= threads && rc[0] >= 4 * threads) {
          EXPECT_EQ(n % threads, 0) << n << " blocks";
        }
      }
    }
}

TEST(GridLoop, TwoThreadsSplitTheBenchmarkSizesEvenly) {
  const Exec e{Backend::Tbb, 2};
  EXPECT_EQ(blocks_of(e, 181, 361).size(), 4u);   // 65k points: ~16k each
  EXPECT_EQ(blocks_of(e, 226, 360).size(), 4u);   // 81k points: 4, not 5 (one thread idle)
  EXPECT_EQ(blocks_of(e, 480, 640).size(), 8u);   // capped at 4 per thread
  EXPECT_EQ(blocks_of(e, 1024, 2048).size(), 8u);
  EXPECT_EQ(blocks_of(e, 20, 100).size(), 1u);    // 2k points: one block
}

}  // namespace
}  // namespace dualmap
