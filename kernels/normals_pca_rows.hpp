#pragma once
// CPU row loop of kernel "normals", PCA method: the results of gpu::normal_at (method Pca)
// bit for bit (test NormalsPcaRows.*), arranged for speed. Per block of vertex rows:
//  - the block's rows and the window's halo rows are copied once into x, y, z arrays (SoA), and
//    the mesh edges into two bit rows per grid row (H: edge to the right neighbour both ways,
//    V: edge to the neighbour below both ways);
//  - a vertex whose window is entirely mesh-connected along its rows and along its centre
//    column (a few word tests on H and V) reaches every cell of its window, the set
//    pca_window_reach would find; runs of such vertices sum their window moments in 8 lanes
//    (consecutive columns) with the same IEEE operations in the same row-major order as
//    normal_pca, then each lane ends in gpu::pca_normal_from_sums;
//  - every other vertex (near holes, depth jumps and the grid border) calls gpu::normal_at.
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

}  // namespace dualmap::detail
