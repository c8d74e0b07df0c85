#include "kernels/grid_loop.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

namespace dualmap::detail {

int rows_per_block(const Exec& exec, int rows, int cols) {
  const int threads = thread_count(exec);
  if (exec.backend == Backend::Serial || threads == 1) return rows;
  // Blocks of ~16k points or more, at most 4 per thread, and a multiple of the thread count
  // once there are enough for every thread (5 blocks on 2 threads would leave one thread
  // a block longer than the other: 226x360 ran at 1.55x serial, 4 blocks at 1.8x).
  const long long min_points = 16384;
  const long long points = static_cast<long long>(rows) * cols;
  long long blocks = (points + min_points / 2) / min_points;  // nearest
  if (blocks > 4LL * threads) blocks = 4LL * threads;
  if (blocks >= threads) blocks -= blocks % threads;
  if (blocks < 1) blocks = 1;
  if (blocks > rows) blocks = rows;
  return static_cast<int>((rows + blocks - 1) / blocks);
}

void run_blocks(const Exec& exec, int blocks, void (*body)(void*, int), void* ctx) {
  if (blocks <= 0) return;
  const int threads = thread_count(exec);
  if (blocks == 1 || exec.backend == Backend::Serial || threads == 1) {
    for (int b = 0; b < blocks; ++b) body(ctx, b);
  } else if (exec.backend == Backend::OpenMP) {
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1)
    for (int b = 0; b < blocks; ++b) body(ctx, b);
  } else {
    tbb_arena(threads).execute([&] {  // kernels/backend.hpp: kept per calling thread
      tbb::parallel_for(tbb::blocked_range<int>(0, blocks, 1),
                        [&](const tbb::blocked_range<int>& r) {
                          for (int b = r.begin(); b < r.end(); ++b) body(ctx, b);
                        },
                        tbb::simple_partitioner());
    });
  }
}

}  // namespace dualmap::detail
