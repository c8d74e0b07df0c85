#pragma once
// The loops every grid kernel runs:
//  - for_each_cell: f(r, c, i) for each cell i = r * cols + c of a rows x cols grid, through
//    parallel_for_chunks, tracking (r, c) incrementally (no division per element);
//  - for_each_row_block: f(r0, r1) over a few blocks of whole rows (about 4 per thread, so a
//    65k-point scan is a handful of tasks, not thousands), for the row-wise kernels that keep
//    per-row scratch (kernels/mesh_rows.hpp). The blocks never change what is computed.
#include <cstddef>
#include <cstdint>

#include "kernels/backend.hpp"

namespace dualmap::detail {

template <class F>
void for_each_cell(const Exec& exec, int rows, int cols, F&& f) {
  const size_t n = static_cast<size_t>(rows) * static_cast<size_t>(cols);
  if (n == 0) return;
  const auto ucols = static_cast<uint32_t>(cols);
  parallel_for_chunks(exec, n, [&](size_t b, size_t e) {
    uint32_t r = static_cast<uint32_t>(b / ucols), c = static_cast<uint32_t>(b % ucols);
    for (size_t i = b; i < e; ++i) {
      f(r, c, i);
      if (++c == ucols) {
        c = 0;
        ++r;
      }
    }
  });
}

/// Runs body(ctx, block) for block in [0, blocks) on exec's CPU back-end (TBB in a cached
/// arena of thread_count(exec) threads, OpenMP static schedule, or serially).
void run_blocks(const Exec& exec, int blocks, void (*body)(void*, int), void* ctx);

/// Rows per block for a grid of `rows` rows of `cols` points on exec: one block serially,
/// else about 4 blocks per thread and at least ~16k points per block.
int rows_per_block(const Exec& exec, int rows, int cols);

/// f(r0, r1) for consecutive row blocks [r0, r1) covering [0, rows).
template <class F>
void for_each_row_block(const Exec& exec, int rows, int cols, F&& f) {
  if (rows <= 0 || cols <= 0) return;
  const int per = rows_per_block(exec, rows, cols);
  const int blocks = (rows + per - 1) / per;
  struct Ctx {
    F* f;
    int per, rows;
  } ctx{&f, per, rows};
  run_blocks(exec, blocks, [](void* p, int b) {
    Ctx& c = *static_cast<Ctx*>(p);
    const int r0 = b * c.per;
    const int r1 = r0 + c.per < c.rows ? r0 + c.per : c.rows;
    (*c.f)(r0, r1);
  }, &ctx);
}

}  // namespace dualmap::detail
