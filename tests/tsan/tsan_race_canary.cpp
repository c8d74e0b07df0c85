// The TSan run's own check (tests/tsan/CMakeLists.txt, docs/hardening.md section 3): three
// deliberately racy kernel loops run on the OpenMP back-end through the two loops every kernel
// takes (dualmap::parallel_for: static schedule; detail::for_each_cell / run_blocks: dynamic
// schedule), under the same TSAN_OPTIONS and suppressions (tools/sanitizer/
// tsan.supp) as the kernel tests. ctest expects a ThreadSanitizer data-race report whose first
// access is in this file, so a suppression (or an Archer / libomp setting) that hid races in
// our loops would fail these cases. `clean` is the same loop written correctly: it must pass
// without any report, so a report on the racy cases comes from the bug, not from the harness.
//   tsan_race_canary shared     every item adds to one shared sum (a missing reduction)
//   tsan_race_canary neighbour  item i also writes out[i + 1], its neighbour's output (crosses
//                               the chunk boundary between the two threads)
//   tsan_race_canary blocks     every grid cell adds to one shared count (row blocks, dynamic
//                               schedule; repeated until both threads ran blocks)
//   tsan_race_canary clean      item i writes only out[i]; cell i only its own count
#include <omp.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <vector>

#include "kernels/backend.hpp"
#include "kernels/grid_loop.hpp"

namespace {

using dualmap::Backend;
using dualmap::Exec;

// 4 chunks of 1024 items (detail::openmp_for): on 2 threads, items 0-2047 and 2048-4095.
constexpr size_t kItems = 4096;
const Exec kOpenMP2{Backend::OpenMP, 2};

double racy_shared_sum(const std::vector<double>& x) {
  double sum = 0.0;
  dualmap::parallel_for(kOpenMP2, x.size(), [&](size_t i) { sum += x[i]; });  // the race
  return sum;
}

std::vector<double> racy_neighbour_write(const std::vector<double>& x) {
  std::vector<double> out(x.size() + 1, 0.0);
  dualmap::parallel_for(kOpenMP2, x.size(), [&](size_t i) {
    out[i] = x[i];
    out[i + 1] = x[i];  // the race: out[2048] is item 2048's output, written by item 2047 too
  });
  return out;
}

// 256 x 256 cells in 8 row blocks of 32 rows (detail::rows_per_block on 2 threads).
constexpr int kRows = 256, kCols = 256;

// Which blocks go to which thread is up to libomp's dynamic schedule (one fast thread may take
// them all): each of the first two blocks waits (at most 2 s) until the other has started, and
// the loop is repeated (up to 20 times) until both threads ran blocks. The wait orders the two
// blocks' starts only, not their writes to `count`, so those stay a race.
long racy_blocks_count() {
  long count = 0;
  for (int attempt = 0; attempt < 20; ++attempt) {
    std::vector<int> row_thread(kRows, -1);
    std::atomic<int> started{0};
    dualmap::detail::for_each_row_block(kOpenMP2, kRows, kCols, [&](int r0, int r1) {
      started.fetch_add(1);
      const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
      while (started.load() < 2 && std::chrono::steady_clock::now() < deadline) {
      }
      for (int r = r0; r < r1; ++r) {
        row_thread[static_cast<size_t>(r)] = omp_get_thread_num();
        for (int c = 0; c < kCols; ++c) ++count;  // the race
      }
    });
    bool two_threads = false;
    for (int t : row_thread) two_threads |= t != row_thread[0];
    if (two_threads) break;
  }
  return count;
}

std::vector<uint32_t> clean_cell_counts() {
  std::vector<uint32_t> count(static_cast<size_t>(kRows) * kCols, 0);
  dualmap::detail::for_each_cell(kOpenMP2, kRows, kCols,
                                 [&](uint32_t r, uint32_t c, size_t i) { count[i] += r + c; });
  return count;
}

std::vector<double> clean_own_write(const std::vector<double>& x) {
  std::vector<double> out(x.size(), 0.0);
  dualmap::parallel_for(kOpenMP2, x.size(), [&](size_t i) { out[i] = 2.0 * x[i]; });
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s shared|neighbour|blocks|clean\n", argv[0]);
    return 2;
  }
  std::vector<double> x(kItems);
  for (size_t i = 0; i < kItems; ++i) x[i] = static_cast<double>(i % 7);
  if (std::strcmp(argv[1], "shared") == 0) {
    std::printf("shared sum %.1f\n", racy_shared_sum(x));
  } else if (std::strcmp(argv[1], "neighbour") == 0) {
    std::printf("neighbour out[2048] %.1f\n", racy_neighbour_write(x)[2048]);
  } else if (std::strcmp(argv[1], "blocks") == 0) {
    std::printf("blocks count %ld\n", racy_blocks_count());
  } else if (std::strcmp(argv[1], "clean") == 0) {
    const std::vector<double> out = clean_own_write(x);
    for (size_t i = 0; i < kItems; ++i) {
      if (out[i] != 2.0 * x[i]) {
        std::fprintf(stderr, "clean: out[%zu] = %g, expected %g\n", i, out[i], 2.0 * x[i]);
        return 1;
      }
    }
    const std::vector<uint32_t> cells = clean_cell_counts();
    for (size_t i = 0; i < cells.size(); ++i) {
      const auto expected = static_cast<uint32_t>(i / kCols + i % kCols);
      if (cells[i] != expected) {
        std::fprintf(stderr, "clean: cell %zu = %u, expected %u\n", i, cells[i], expected);
        return 1;
      }
    }
    std::printf("clean: %zu items, %zu cells, no race\n", kItems, cells.size());
  } else {
    std::fprintf(stderr, "unknown case '%s' (shared, neighbour, blocks, clean)\n", argv[1]);
    return 2;
  }
  return 0;
}
