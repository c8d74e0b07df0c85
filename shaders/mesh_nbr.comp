#version 450
// Kernel "mesh", pass 2: neighbour bits per vertex from the cell flags of pass 1 (mesh.comp).
// GLSL twin of mesh_nbr_bits and mesh_vertex_nbr in kernels/mesh_element.hpp (line by line). Flags and bits are
// bytes packed 4 per uint (byte k of word i = vertex 4i+k); one invocation does 4 vertices.
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(local_size_x = DUALMAP_WORKGROUP_SIZE) in;
layout(std430, binding = 0) readonly buffer Xyz { float xyz[]; };  // pass 1 only
layout(std430, binding = 1) readonly buffer Tri { uint tri_words[]; };
layout(std430, binding = 2) writeonly buffer Nbr { uint nbr_words[]; };
layout(push_constant) uniform Push { MeshParamsGpu prm; };

const uint kMeshTriUpper = 1u;
const uint kMeshTriLower = 2u;

uint tri_at(uint i) { return (tri_words[i >> 2u] >> ((i & 3u) * 8u)) & 0xffu; }

uint mesh_nbr_bits(uint t_here, uint t_up, uint t_left, uint t_diag) {
  const uint b0 = ((t_here & kMeshTriUpper) | (t_up & kMeshTriLower)) != 0u ? 1u : 0u;    // (0,+1)
  const uint b1 = t_here != 0u ? 2u : 0u;                                                 // (+1,+1)
  const uint b2 = ((t_here & kMeshTriLower) | (t_left & kMeshTriUpper)) != 0u ? 4u : 0u;  // (+1,0)
  const uint b3 = ((t_left & kMeshTriUpper) | (t_diag & kMeshTriLower)) != 0u ? 8u : 0u;  // (0,-1)
  const uint b4 = t_diag != 0u ? 16u : 0u;                                                // (-1,-1)
  const uint b5 = ((t_up & kMeshTriLower) | (t_diag & kMeshTriUpper)) != 0u ? 32u : 0u;   // (-1,0)
  return b0 | b1 | b2 | b3 | b4 | b5;
}

uint mesh_vertex_nbr(uint r, uint c) {
  const uint t_here = tri_at(r * prm.cols + c);                                 // cell (r, c)
  const uint t_up = r > 0u ? tri_at((r - 1u) * prm.cols + c) : 0u;              // cell (r-1, c)
  const uint t_left = c > 0u ? tri_at(r * prm.cols + c - 1u) : 0u;              // cell (r, c-1)
  const uint t_diag = (r > 0u && c > 0u) ? tri_at((r - 1u) * prm.cols + c - 1u) : 0u;
  return mesh_nbr_bits(t_here, t_up, t_left, t_diag);
}

void main() {
  const uint word = DUALMAP_ITEM_INDEX();
  const uint n = prm.rows * prm.cols;
  if (4u * word >= n) return;
  uint packed = 0u;
  for (uint k = 0u; k < 4u; ++k) {
    const uint i = 4u * word + k;
    if (i < n) packed |= mesh_vertex_nbr(i / prm.cols, i % prm.cols) << (8u * k);
  }
  nbr_words[word] = packed;
}
