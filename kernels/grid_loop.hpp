#pragma once
// The loops every grid kernel runs:
//  - for_each_cell: f(r, c, i) for each cell i = r * cols + c of a rows x cols grid, over
//    the row blocks below (no division per element);
//  - for_each_row_block: f(r0, r1) over a few blocks of whole rows (about 4 per thread, so a
//    65k-point scan is a handful of tasks, not thousands), for the row-wise kernels that keep
//    per-row scratch (kernels/mesh_rows.hpp). The blocks never change what is computed.
#include <cstddef>
#include <cstdint>

#include "kernels/backend.hpp"

namespace dualmap::detail {

/// Runs body(ctx, block) for block in [0, blocks) on exec's CPU back-end (TBB in the calling
/// thread's cached arena of thread_count(exec) threads, detail::tbb_arena; OpenMP; or serially).
void run_blocks(const Exec& exec, int blocks, void (*body)(void*, int), void* ctx);

/// Rows per block for a grid of `rows` rows of `cols` points on exec: one block serially,
/// else blocks of ~16k points or more, at most 4 per thread, a multiple of the thread count
/// when there are at least as many blocks as threads.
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

/// f(r, c, i) for each cell i = r * cols + c, over row blocks (for_each_row_block), in row
/// order within a block.
template <class F>
void for_each_cell(const Exec& exec, int rows, int cols, F&& f) {
  for_each_row_block(exec, rows, cols, [&](int r0, int r1) {
    const auto ucols = static_cast<uint32_t>(cols);
    size_t i = static_cast<size_t>(r0) * ucols;
    for (uint32_t r = static_cast<uint32_t>(r0); r < static_cast<uint32_t>(r1); ++r)
      for (uint32_t c = 0; c < ucols; ++c, ++i) f(r, c, i);
  });
}

}  // namespace dualmap::detail
