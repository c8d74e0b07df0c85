#pragma once
// CPU row loops of kernels "mesh" and "normals" (Triangle method): the same element functions
// as the per-element reference (mesh_cell_flags, mesh_vertex_nbr, normal_triangle), arranged
// so that each vertex's edge limit and each triangle's cross product and weight are computed
// once (not once per incident cell / vertex) and every inner loop runs over contiguous
// per-row arrays without branches, which the compiler vectorizes. Results are bit-identical
// to the reference element functions (test MeshRows.*): the same operations in the same order.
//
// A block of vertex rows [r0, r1) needs cell rows r0-1 .. r1-1 and vertex rows r0-1 .. r1;
// the rows just outside the block are recomputed locally (never written), so blocks are
// independent and the split never changes the result.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "kernels/mesh_element.hpp"
#include "kernels/normals_element.hpp"

namespace dualmap {
struct Scan;
}

namespace dualmap::detail {

/// What a row block computes.
enum class RowMode {
  Mesh,             // tri + nbr
  MeshAndNormals,   // tri + nbr + Triangle normals (one pass)
  NormalsFromMesh,  // Triangle normals from given tri flags
};

struct RowKernelArgs {
  const float* xyz = nullptr;
  int rows = 0, cols = 0;
  gpu::MeshParamsGpu mesh{};
  gpu::vec3 origin{0.0f, 0.0f, 0.0f};
  uint8_t* tri = nullptr;        // written (Mesh*) or read (NormalsFromMesh)
  uint8_t* nbr = nullptr;        // written (Mesh*)
  float* normal = nullptr;       // 3 per vertex, written (*Normals*)
  float* planarity = nullptr;    // 1 per vertex, written (*Normals*)
};

/// Asks for the points of columns [c0, c1) of row r, which a row loop reads one row later:
/// the hardware prefetcher alone leaves the loops waiting on memory for big scans.
inline void prefetch_row_points(const RowKernelArgs& a, int r, size_t c0, size_t c1) {
  const char* q = reinterpret_cast<const char*>(
      a.xyz + 3 * (static_cast<size_t>(r) * static_cast<size_t>(a.cols) + c0));
  for (size_t o = 0; o < 12 * (c1 - c0); o += 64) __builtin_prefetch(q + o, 0, 3);
}

/// Arguments for `scan` with mesh parameters prm (outputs left null).
RowKernelArgs row_kernel_args(const Scan& scan, const gpu::MeshParamsGpu& prm);

/// Vertex rows [r0, r1) of the kernels selected by mode.
void run_row_block(RowMode mode, const RowKernelArgs& a, int r0, int r1);

}  // namespace dualmap::detail
