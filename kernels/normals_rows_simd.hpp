#pragma once
// The AVX-512 row loop of kernel "normals" (Triangle method from given mesh flags;
// kernels/normals_rows_avx512.cpp): the same results as the portable row loop
// (kernels/mesh_rows.cpp), bit for bit, in one register pass per 16 vertices.
#include "kernels/mesh_rows.hpp"

namespace dualmap::detail {

/// Vertex rows [r0, r1) of RowMode::NormalsFromMesh on the AVX-512 path; false (nothing done)
/// where the CPU lacks AVX-512F, the build is not x86-64, or force_portable_normal_rows is on.
bool run_normals_block_avx512(const RowKernelArgs& a, int r0, int r1);

/// Tests: on = every call of the normals row loops takes the portable path, for the Triangle
/// method (kernels/mesh_rows.cpp) and the PCA method (the 4-lane loop of
/// kernels/normals_pca_rows.cpp). Process-wide; not thread-safe.
void force_portable_normal_rows(bool on);
bool portable_normal_rows_forced();

}  // namespace dualmap::detail
