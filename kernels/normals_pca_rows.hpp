#pragma once
// CPU row loop of kernel "normals", PCA method: the results of gpu::normal_at (method Pca)
// bit for bit (test NormalsPcaRows.*), arranged for speed. Per block of vertex rows:
//  - the block's rows and the window's halo rows are copied once into x, y, z arrays (SoA), and
//    the mesh edges into bit rows (H: edge to the right neighbour both ways, V: edge to the
//    neighbour below both ways, and one row per edge direction);
//  - per vertex, the window cells mesh-connected to it (pca_window_reach's set): all of them
//    when its window rows are unbroken chains joined by its centre column (a few word tests on
//    H and V), else the bit-parallel fixpoint pca_reach_from_edges;
//  - the window moments of consecutive columns in lanes (kernels/normals_pca_lanes.hpp: 16 lanes
//    on CPUs with AVX-512F, kernels/normals_pca_rows_avx512.cpp, else 4), each lane over its
//    reached cells with the same IEEE operations in the same row-major order as normal_pca,
//    then pca_eigen and pca_finish in lanes. Fully connected columns are read from their fast
//    bit; only the other columns get reach words.
#include <cstddef>
#include <cstdint>

#include "kernels/normals_element.hpp"

namespace dualmap::detail {

struct PcaRowArgs {
  const float* xyz = nullptr;    // 3 per vertex
  const uint8_t* nbr = nullptr;  // Mesh::nbr
  gpu::NormalParamsGpu prm{};    // method Pca
  float* normal = nullptr;       // 3 per vertex, written
  float* planarity = nullptr;    // 1 per vertex, written
};

/// PCA normals and planarity of vertex rows [r0, r1) (0 <= r0 <= r1 <= prm.rows). Blocks are
/// independent (they read the rows around them, write only their own).
void run_pca_row_block(const PcaRowArgs& a, int r0, int r1);

/// Most lanes a lane row uses (the scratch rows are padded for it).
constexpr int kPcaMaxLanes = 16;

/// One vertex row of the lane loop: the SoA copy of the block's rows, the reach words of the
/// row's columns, and where the results go.
struct PcaLaneRow {
  const float* x = nullptr;  ///< SoA x, y, z of the block: local row lr at lr * stride, column c
  const float* y = nullptr;  ///< at c + pad; zero for pad columns each side, and kPcaMaxLanes
  const float* z = nullptr;  ///< more on the right
  size_t stride = 0;
  int pad = 0;
  int lrow = 0;    ///< local row of the vertex row
  int half = 0;    ///< window / 2
  int window = 0;
  int cols = 0;
  const uint64_t* fast = nullptr;   ///< bit 64 + c: column c's window is fully connected (all
                                    ///< window x window cells, no reach words); 0 past cols
  const uint32_t* reach = nullptr;  ///< per other column: window reach words, then the count;
  size_t rstride = 0;               ///< the kPcaMaxLanes columns past cols reach nothing
  size_t row_i = 0;                 ///< grid index of column 0 of the row
  gpu::NormalParamsGpu prm{};
  float* normal = nullptr;
  float* planarity = nullptr;
};

/// For every column of `row` whose fast bit is clear: its reach words (the window cells
/// mesh-connected to the centre, gpu::pca_reach_from_edges; nothing for a non-finite centre)
/// and their count into `reach` (row.reach's layout: column c at c * row.rstride), 8 columns
/// at a time in AVX-512 lanes (one packed 64-bit window per lane). `bits`: the edge bit planes
/// of run_pca_row_block (local row lr at lr * row_bits, plane 2 + k = edge direction k at
/// (2 + k) * words, bit 64 + c = column c). False (nothing done) where the CPU lacks AVX-512F,
/// the window is over 7, the build is not GCC on x86-64, or force_portable_normal_rows is on.
bool run_pca_reach_row_avx512(const PcaLaneRow& row, const uint64_t* bits, size_t row_bits,
                              int words, uint32_t* reach);

/// The lane loop of one row in 16 AVX-512 lanes; false (nothing done) where the CPU lacks
/// AVX-512F, the build is not GCC on x86-64, or force_portable_normal_rows
/// (kernels/normals_rows_simd.hpp) is on.
bool run_pca_lane_row_avx512(const PcaLaneRow& row);

}  // namespace dualmap::detail
