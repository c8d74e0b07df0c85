#version 450
// Kernel "mesh", pass 1: triangle flags per cell. GLSL twin of mesh_edge_limit,
// mesh_vertex_limit, min_of, mesh_edge_ok, mesh_view_ok, mesh_cell_eval and mesh_cell_flags in
// kernels/mesh_element.hpp (line by line; squared edge lengths against squared limits).
// The uint8_t flags of Mesh::tri are packed 4 per uint (byte k of word i = cell 4i+k, little
// endian as the host vector), so one invocation computes 4 consecutive cells.
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(local_size_x = DUALMAP_WORKGROUP_SIZE) in;
layout(std430, binding = 0) readonly buffer Xyz { float xyz[]; };
layout(std430, binding = 1) writeonly buffer Tri { uint tri_words[]; };
layout(std430, binding = 2) writeonly buffer Nbr { uint nbr_words[]; };  // pass 2 (mesh_nbr)
layout(push_constant) uniform Push { MeshParamsGpu prm; };

#include "glsl_compat.glsl"

const uint kMeshTriUpper = 1u;  // (r,c), (r,c+1), (r+1,c+1)
const uint kMeshTriLower = 2u;  // (r,c), (r+1,c), (r+1,c+1)

vec3 load_point(uint i) { return vec3(xyz[3u * i], xyz[3u * i + 1u], xyz[3u * i + 2u]); }

float mesh_edge_limit(float rho) {
  precise float r = prm.max_edge + prm.max_edge_rel * rho;
  return r;
}

float mesh_vertex_limit(vec3 p, vec3 origin) {
  precise float lim = mesh_edge_limit(length3(p - origin));
  return all_finite(p) && lim >= 0.0 ? lim : -1.0;
}

float min_of(float a, float b) { return a < b ? a : b; }

bool mesh_edge_ok(vec3 e, float la, float lb) {
  const float l = min_of(la, lb);
  precise float ee = dot3(e, e);
  precise float ll = l * l;
  return l >= 0.0 && ee <= ll;
}

bool mesh_view_ok(vec3 va, float ra, float inv_ra, vec3 n) {
  precise float dv = dot3(va, n) * inv_ra;
  precise float nn = dot3(n, n);
  precise float mc = prm.min_cos_view * prm.min_cos_view;
  precise float lhs = dv * dv;
  precise float rhs = mc * nn;
  return nn > 0.0 && ra > 0.0 && lhs >= rhs;
}

uint mesh_cell_eval(vec3 p00, vec3 p01, vec3 p10, vec3 p11, float l00, float l01, float l10,
                    float l11, vec3 origin) {
  const vec3 e_top = p01 - p00, e_diag = p11 - p00, e_left = p10 - p00;
  const vec3 e_right = p11 - p01, e_bottom = p11 - p10;
  const vec3 n_up = cross3(e_top, e_diag);
  const vec3 n_lo = cross3(e_diag, e_left);
  const vec3 va = p00 - origin;
  precise float ra = length3(va);
  precise float inv_ra = 1.0 / ra;
  const bool diag_ok = mesh_edge_ok(e_diag, l00, l11);
  const bool up = diag_ok && mesh_edge_ok(e_top, l00, l01) && mesh_edge_ok(e_right, l01, l11) &&
                  mesh_view_ok(va, ra, inv_ra, n_up);
  const bool lo = diag_ok && mesh_edge_ok(e_left, l00, l10) &&
                  mesh_edge_ok(e_bottom, l10, l11) && mesh_view_ok(va, ra, inv_ra, n_lo);
  return (up ? kMeshTriUpper : 0u) | (lo ? kMeshTriLower : 0u);
}

uint mesh_cell_flags(uint r, uint c) {
  if (r + 1u >= prm.rows || c + 1u >= prm.cols) return 0u;
  const vec3 origin = vec3(prm.origin_x, prm.origin_y, prm.origin_z);
  const vec3 p00 = load_point(r * prm.cols + c);
  const vec3 p01 = load_point(r * prm.cols + c + 1u);
  const vec3 p10 = load_point((r + 1u) * prm.cols + c);
  const vec3 p11 = load_point((r + 1u) * prm.cols + c + 1u);
  return mesh_cell_eval(p00, p01, p10, p11, mesh_vertex_limit(p00, origin),
                        mesh_vertex_limit(p01, origin), mesh_vertex_limit(p10, origin),
                        mesh_vertex_limit(p11, origin), origin);
}

void main() {
  const uint word = DUALMAP_ITEM_INDEX();
  const uint n = prm.rows * prm.cols;
  if (4u * word >= n) return;
  uint packed = 0u;
  const uint r = (4u * word) / prm.cols, c0 = (4u * word) % prm.cols;
  if (r + 1u < prm.rows && c0 + 4u < prm.cols) {
    // The usual word: four cells of one row that all have a right and a lower neighbour. Their
    // 10 corners and vertex limits are loaded and computed once (mesh_cell_flags would take 16
    // and 16: lavapipe does not merge repeated buffer loads); the same operands, the same bits.
    const vec3 origin = vec3(prm.origin_x, prm.origin_y, prm.origin_z);
    vec3 top[5], bot[5];
    float l_top[5], l_bot[5];
    for (uint k = 0u; k < 5u; ++k) {
      top[k] = load_point(r * prm.cols + c0 + k);
      bot[k] = load_point((r + 1u) * prm.cols + c0 + k);
      l_top[k] = mesh_vertex_limit(top[k], origin);
      l_bot[k] = mesh_vertex_limit(bot[k], origin);
    }
    for (uint k = 0u; k < 4u; ++k)
      packed |= mesh_cell_eval(top[k], top[k + 1u], bot[k], bot[k + 1u], l_top[k], l_top[k + 1u],
                               l_bot[k], l_bot[k + 1u], origin) << (8u * k);
  } else {
    for (uint k = 0u; k < 4u; ++k) {
      const uint i = 4u * word + k;
      if (i < n) packed |= mesh_cell_flags(i / prm.cols, i % prm.cols) << (8u * k);
    }
  }
  tri_words[word] = packed;
}
