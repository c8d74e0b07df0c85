#pragma once
// Element functions of kernel "mesh" (Przybylski & Putz §3), in the C++ subset that GLSL
// mirrors (shaders/mesh.comp ports them line by line; buffers become SSBO globals, `uint8_t`
// flags become uints). See kernels/mesh.hpp for the triangle layout and conditions.
//
// Written for speed as well as for GLSL: no sqrt in the edge tests (squared lengths against
// squared limits), the per-vertex edge limit computed once per vertex (mesh_vertex_limit; the
// CPU loop caches it per row, GLSL recomputes it, same value), min by comparison (not fmin),
// and the validity tests folded into the limits, so the CPU loops over a row are branch-free
// and vectorize (kernels/mesh_rows.hpp). Where the C++ combines comparisons with `&` on bools
// the GLSL twin writes `&&`: every operand is a side-effect-free comparison, so both agree;
// `&` is what GCC's vectorizer turns into masks here (measured: `&&` chains this long stay
// branches).
#include "kernels/glsl_compat.hpp"

namespace dualmap::gpu {

inline constexpr uint kMeshTriUpper = 1u;  // (r,c), (r,c+1), (r+1,c+1)
inline constexpr uint kMeshTriLower = 2u;  // (r,c), (r+1,c), (r+1,c+1)

/// Longest admissible edge next to a vertex at range `rho` metres.
inline float mesh_edge_limit(float rho, MeshParamsGpu prm) {
  return prm.max_edge + prm.max_edge_rel * rho;
}

/// Edge limit of vertex p: mesh_edge_limit(|p - origin|) (>= 0) for a finite point, -1 for an
/// invalid one (NaN / infinite coordinate, or a limit that is NaN because the range
/// overflowed with max_edge_rel = 0), so a negative limit marks "no vertex".
inline float mesh_vertex_limit(vec3 p, vec3 origin, MeshParamsGpu prm) {
  const float lim = mesh_edge_limit(length(p - origin), prm);
  return (all_finite(p) & (lim >= 0.0f)) ? lim : -1.0f;
}

/// min(a, b) by one comparison (GLSL: the same ternary; both operands are never NaN here).
inline float min_of(float a, float b) { return a < b ? a : b; }

/// Edge e between vertices of limits la, lb passes when both vertices are valid and
/// |e| <= min(la, lb) — the limit at the nearer end, as mesh_edge_limit is monotone in the
/// range — tested as |e|^2 <= min(la, lb)^2 (no sqrt).
inline bool mesh_edge_ok(vec3 e, float la, float lb) {
  const float l = min_of(la, lb);
  return (l >= 0.0f) & (dot(e, e) <= l * l);
}

/// The viewing-angle test of P&P §3 for a triangle with (unnormalised) normal n at the cell's
/// (r,c) vertex, va = p_rc - origin: |dot(va / |va|, n)| >= min_cos_view * |n|, squared:
/// (dot(va, n) / |va|)^2 >= min_cos_view^2 * |n|^2 (one division per cell, shared through
/// inv_ra = 1 / |va|). Degenerate triangles (|n| = 0) and va = 0 fail.
inline bool mesh_view_ok(vec3 va, float ra, float inv_ra, vec3 n, MeshParamsGpu prm) {
  const float dv = dot(va, n) * inv_ra;
  const float nn = dot(n, n);
  const float mc = prm.min_cos_view * prm.min_cos_view;
  return (nn > 0.0f) & (ra > 0.0f) & (dv * dv >= mc * nn);
}

/// Triangle flags (kMeshTriUpper | kMeshTriLower) of the cell with corners p00 = (r,c),
/// p01 = (r,c+1), p10 = (r+1,c), p11 = (r+1,c+1) and their mesh_vertex_limit values l00..l11.
/// Also returns both triangles' cross products, wound along cross(d/dcol, d/drow) as the
/// normals kernel wants them (normals_element.hpp): n_up = cross(p01-p00, p11-p00),
/// n_lo = cross(p11-p00, p10-p00) (twice the area times the unit normal).
/// A triangle is valid when its three edges pass mesh_edge_ok (which needs all three vertices
/// valid) and mesh_view_ok.
inline uint mesh_cell_eval(vec3 p00, vec3 p01, vec3 p10, vec3 p11, float l00, float l01,
                           float l10, float l11, vec3 origin, MeshParamsGpu prm, vec3& n_up,
                           vec3& n_lo) {
  const vec3 e_top = p01 - p00, e_diag = p11 - p00, e_left = p10 - p00;
  const vec3 e_right = p11 - p01, e_bottom = p11 - p10;
  n_up = cross(e_top, e_diag);
  n_lo = cross(e_diag, e_left);
  const vec3 va = p00 - origin;
  const float ra = length(va);
  const float inv_ra = 1.0f / ra;
  const bool diag_ok = mesh_edge_ok(e_diag, l00, l11);
  const bool up = diag_ok & mesh_edge_ok(e_top, l00, l01) & mesh_edge_ok(e_right, l01, l11) &
                  mesh_view_ok(va, ra, inv_ra, n_up, prm);
  const bool lo = diag_ok & mesh_edge_ok(e_left, l00, l10) & mesh_edge_ok(e_bottom, l10, l11) &
                  mesh_view_ok(va, ra, inv_ra, n_lo, prm);
  return (up ? kMeshTriUpper : 0u) | (lo ? kMeshTriLower : 0u);
}

/// Triangle flags of the cell whose top-left vertex is (r, c); 0 in the last row and column.
/// xyz: 3 floats per vertex, NaN = no return. (Reference form of the CPU row loop, and what
/// shaders/mesh.comp computes per cell.)
inline uint mesh_cell_flags(const float* xyz, uint r, uint c, MeshParamsGpu prm) {
  if (r + 1u >= prm.rows || c + 1u >= prm.cols) return 0u;
  const vec3 origin = {prm.origin_x, prm.origin_y, prm.origin_z};
  const vec3 p00 = load_point(xyz, r * prm.cols + c);
  const vec3 p01 = load_point(xyz, r * prm.cols + c + 1u);
  const vec3 p10 = load_point(xyz, (r + 1u) * prm.cols + c);
  const vec3 p11 = load_point(xyz, (r + 1u) * prm.cols + c + 1u);
  vec3 n_up, n_lo;
  return mesh_cell_eval(p00, p01, p10, p11, mesh_vertex_limit(p00, origin, prm),
                        mesh_vertex_limit(p01, origin, prm), mesh_vertex_limit(p10, origin, prm),
                        mesh_vertex_limit(p11, origin, prm), origin, prm, n_up, n_lo);
}

/// Neighbour bits of a vertex from the flags of the four cells around it: t_here = cell
/// (r, c), t_up = (r-1, c), t_left = (r, c-1), t_diag = (r-1, c-1) (0 outside the grid).
/// Bit k is set when the edge to the vertex at kNeighbourOffsets[k] =
/// {(0,1),(1,1),(1,0),(0,-1),(-1,-1),(-1,0)} belongs to a valid triangle; each edge lies in at
/// most two triangles, listed per bit below.
inline uint mesh_nbr_bits(uint t_here, uint t_up, uint t_left, uint t_diag) {
  const uint b0 = ((t_here & kMeshTriUpper) | (t_up & kMeshTriLower)) != 0u ? 1u : 0u;    // (0,+1)
  const uint b1 = t_here != 0u ? 2u : 0u;                                                 // (+1,+1)
  const uint b2 = ((t_here & kMeshTriLower) | (t_left & kMeshTriUpper)) != 0u ? 4u : 0u;  // (+1,0)
  const uint b3 = ((t_left & kMeshTriUpper) | (t_diag & kMeshTriLower)) != 0u ? 8u : 0u;  // (0,-1)
  const uint b4 = t_diag != 0u ? 16u : 0u;                                                // (-1,-1)
  const uint b5 = ((t_up & kMeshTriLower) | (t_diag & kMeshTriUpper)) != 0u ? 32u : 0u;   // (-1,0)
  return b0 | b1 | b2 | b3 | b4 | b5;
}

/// Neighbour bits of vertex (r, c) from the cell flags `tri` (mesh_nbr_bits).
inline uint mesh_vertex_nbr(const uint8_t* tri, uint r, uint c, MeshParamsGpu prm) {
  const uint t_here = tri[r * prm.cols + c];                                 // cell (r, c)
  const uint t_up = r > 0u ? uint(tri[(r - 1u) * prm.cols + c]) : 0u;        // cell (r-1, c)
  const uint t_left = c > 0u ? uint(tri[r * prm.cols + c - 1u]) : 0u;        // cell (r, c-1)
  const uint t_diag = (r > 0u && c > 0u) ? uint(tri[(r - 1u) * prm.cols + c - 1u]) : 0u;
  return mesh_nbr_bits(t_here, t_up, t_left, t_diag);
}

}  // namespace dualmap::gpu
