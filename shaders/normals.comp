#version 450
// Kernel "normals": per-vertex normal and planarity. GLSL twin of kernels/normals_element.hpp
// (orient_toward, max_of, triangle_weight, triangle_weight_add, triangle_six_sum,
// normal_from_sums, normal_triangle, normal_pca, normal_at), line by line, except that
// cell_triangle_cross and cell_share are cell_share_of over points loaded once per vertex;
// the eigen-solver is shaders/eigen3.glsl. Mesh::tri / Mesh::nbr bytes arrive packed 4 per
// uint (byte k of word i = vertex 4i+k).
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(local_size_x = DUALMAP_WORKGROUP_SIZE) in;
layout(std430, binding = 0) readonly buffer Xyz { float xyz[]; };
layout(std430, binding = 1) readonly buffer Tri { uint tri_words[]; };
layout(std430, binding = 2) readonly buffer Nbr { uint nbr_words[]; };
layout(std430, binding = 3) writeonly buffer Normal { float normal[]; };  // 3 per vertex
layout(std430, binding = 4) writeonly buffer Planarity { float planarity[]; };
layout(push_constant) uniform Push { NormalParamsGpu prm; };

#include "glsl_compat.glsl"
#include "eigen3.glsl"

const uint kMeshTriUpper = 1u;
const uint kMeshTriLower = 2u;

vec3 load_point(uint i) { return vec3(xyz[3u * i], xyz[3u * i + 1u], xyz[3u * i + 2u]); }
uint tri_at(uint i) { return (tri_words[i >> 2u] >> ((i & 3u) * 8u)) & 0xffu; }
uint nbr_at(uint i) { return (nbr_words[i >> 2u] >> ((i & 3u) * 8u)) & 0xffu; }

vec3 orient_toward(vec3 n, vec3 p, vec3 origin) {
  return dot3(n, origin - p) < 0.0 ? -n : n;
}

float max_of(float a, float b) { return a > b ? a : b; }

struct TriangleWeight {
  vec3 t;
  float area;
};

TriangleWeight triangle_weight(vec3 t, bool valid) {
  const vec3 zero = vec3(0.0, 0.0, 0.0);
  TriangleWeight w;
  w.t = valid ? t : zero;
  precise float len = length3(w.t);
  w.area = len;
  return w;
}

TriangleWeight triangle_weight_add(TriangleWeight a, TriangleWeight b) {
  precise vec3 t = a.t + b.t;
  precise float area = a.area + b.area;
  TriangleWeight s;
  s.t = t;
  s.area = area;
  return s;
}

TriangleWeight triangle_six_sum(TriangleWeight w0, TriangleWeight w1, TriangleWeight w2,
                                TriangleWeight w3, TriangleWeight w4, TriangleWeight w5) {
  const TriangleWeight below = triangle_weight_add(triangle_weight_add(w0, w1), w2);
  const TriangleWeight above = triangle_weight_add(w3, triangle_weight_add(w4, w5));
  return triangle_weight_add(below, above);
}

void normal_from_sums(TriangleWeight s, vec3 p, vec3 origin, out vec3 n_out,
                      out float planarity_out) {
  precise float ss = dot3(s.t, s.t);
  precise float len = sqrt(ss);
  precise float q = 1.0 / (len * s.area);
  const bool ok = q > 0.0 && q <= kFloatMax;
  precise vec3 n = orient_toward(s.t, p, origin) * (s.area * q);
  precise float pl = max_of(1.0 - ss * q, 0.0);
  const vec3 nan3 = vec3(nan_value(), nan_value(), nan_value());
  n_out = ok ? n : nan3;
  planarity_out = ok ? pl : nan_value();
}

// cell_share, in two steps so that normal_triangle loads each point and flag byte once (7
// points and 4 flags instead of 19 and 6: lavapipe does not merge repeated buffer loads, and
// loads dominate its time). cell_flags is 0 where cell_share returns `none`; a clear flag
// gives triangle_weight(t, false) = (+0, +0, +0), +0: the bits of `none`.
uint cell_flags(int cr, int cc) {
  if (cr < 0 || cc < 0 || uint(cr) + 1u >= prm.rows || uint(cc) + 1u >= prm.cols) return 0u;
  return tri_at(uint(cr) * prm.cols + uint(cc));
}

// cell_triangle_cross from the cell's corners p00 (cr, cc), p01 (cr, cc + 1), p10 (cr + 1, cc),
// p11 (cr + 1, cc + 1): the same operands, so the same bits.
TriangleWeight cell_share_of(uint flags, bool upper, vec3 p00, vec3 p01, vec3 p10, vec3 p11) {
  const uint flag = upper ? kMeshTriUpper : kMeshTriLower;
  const bool valid = (flags & flag) != 0u;
  if (upper) return triangle_weight(cross3(p01 - p00, p11 - p00), valid);
  return triangle_weight(cross3(p11 - p00, p10 - p00), valid);
}

// Point (r, c), zero outside the grid (then only read by cells whose flags are 0).
vec3 point_or_zero(int r, int c) {
  if (r < 0 || c < 0 || uint(r) >= prm.rows || uint(c) >= prm.cols) return vec3(0.0, 0.0, 0.0);
  return load_point(uint(r) * prm.cols + uint(c));
}

// p = point (r, c), already loaded by main().
void normal_triangle(uint r, uint c, vec3 p, out vec3 n_out, out float planarity_out) {
  const int ir = int(r), ic = int(c);
  // q_ab = point (r + a, c + b), a, b in {m = -1, 0, p = +1}; (r - 1, c + 1) and (r + 1, c - 1)
  // belong to no incident triangle.
  const vec3 q_mm = point_or_zero(ir - 1, ic - 1), q_m0 = point_or_zero(ir - 1, ic);
  const vec3 q_0m = point_or_zero(ir, ic - 1), q_0p = point_or_zero(ir, ic + 1);
  const vec3 q_p0 = point_or_zero(ir + 1, ic), q_pp = point_or_zero(ir + 1, ic + 1);
  const vec3 unused = vec3(0.0, 0.0, 0.0);
  const uint f_here = cell_flags(ir, ic), f_left = cell_flags(ir, ic - 1);
  const uint f_up = cell_flags(ir - 1, ic), f_diag = cell_flags(ir - 1, ic - 1);
  const TriangleWeight s = triangle_six_sum(
      cell_share_of(f_here, true, p, q_0p, q_p0, q_pp),
      cell_share_of(f_here, false, p, q_0p, q_p0, q_pp),
      cell_share_of(f_left, true, q_0m, p, unused, q_p0),
      cell_share_of(f_up, false, q_m0, unused, p, q_0p),
      cell_share_of(f_diag, true, q_mm, q_m0, q_0m, p),
      cell_share_of(f_diag, false, q_mm, q_m0, q_0m, p));
  normal_from_sums(s, p, vec3(prm.origin_x, prm.origin_y, prm.origin_z), n_out, planarity_out);
}

// Bit k of 4 bytes of a word, byte b to bit b: ((word >> k) & 0x01010101) holds them at
// bits 0, 8, 16, 24, and the product moves them to bits 24, 25, 26, 27 (the other partial
// products land on distinct bits below 24 or above 31: no carries).
uint byte_bits(uint word, uint k) { return (((word >> k) & 0x01010101u) * 0x01020408u) >> 24u; }

// Bit lc = bit k of byte skip + lc of the 12 bytes w0, w1, w2, for the `full` window columns.
uint row_edge_bits(uint w0, uint w1, uint w2, uint k, uint skip, uint full) {
  const uint bits = byte_bits(w0, k) | (byte_bits(w1, k) << 4u) | (byte_bits(w2, k) << 8u);
  return (bits >> skip) & full;
}

void pca_window_reach(uint r, uint c, out uint reach[DUALMAP_PCA_MAX_WINDOW]) {
  const int w = int(prm.window), half_w = int(prm.window / 2u);
  const uint full = (1u << uint(w)) - 1u;
  uint e[6][DUALMAP_PCA_MAX_WINDOW];  // e[k][lr]: bit lc set when cell (lr, lc) has edge k
  for (int lr = 0; lr < w; ++lr) {
    uint e0 = 0u, e1 = 0u, e2 = 0u, e3 = 0u, e4 = 0u, e5 = 0u;
    const int gr = int(r) + lr - half_w;
    const bool inside = int(c) - half_w >= 0 && int(c) + half_w < int(prm.cols);
    if (gr >= 0 && gr < int(prm.rows) && inside) {
      // The window row's w bytes lie in at most 3 words: load those once (nbr_at would load
      // one word per cell) and gather bit k of every byte with row_edge_bits.
      const uint first = uint(gr) * prm.cols + uint(int(c) - half_w);  // byte of lc = 0
      const uint fw = first >> 2u, lw = (first + uint(w) - 1u) >> 2u, skip = first & 3u;
      const uint w0 = nbr_words[fw];
      const uint w1 = lw > fw ? nbr_words[fw + 1u] : 0u;
      const uint w2 = lw > fw + 1u ? nbr_words[fw + 2u] : 0u;
      e0 = row_edge_bits(w0, w1, w2, 0u, skip, full);
      e1 = row_edge_bits(w0, w1, w2, 1u, skip, full);
      e2 = row_edge_bits(w0, w1, w2, 2u, skip, full);
      e3 = row_edge_bits(w0, w1, w2, 3u, skip, full);
      e4 = row_edge_bits(w0, w1, w2, 4u, skip, full);
      e5 = row_edge_bits(w0, w1, w2, 5u, skip, full);
    } else if (gr >= 0 && gr < int(prm.rows)) {
      for (int lc = 0; lc < w; ++lc) {
        const int gc = int(c) + lc - half_w;
        if (gc < 0 || gc >= int(prm.cols)) continue;
        const uint bits = nbr_at(uint(gr) * prm.cols + uint(gc));
        e0 |= (bits & 1u) << uint(lc);
        e1 |= ((bits >> 1u) & 1u) << uint(lc);
        e2 |= ((bits >> 2u) & 1u) << uint(lc);
        e3 |= ((bits >> 3u) & 1u) << uint(lc);
        e4 |= ((bits >> 4u) & 1u) << uint(lc);
        e5 |= ((bits >> 5u) & 1u) << uint(lc);
      }
    }
    e[0][lr] = e0;
    e[1][lr] = e1;
    e[2][lr] = e2;
    e[3][lr] = e3;
    e[4][lr] = e4;
    e[5][lr] = e5;
    reach[lr] = 0u;
  }
  // Every window row an unbroken chain through the centre column and the centre column
  // unbroken: the fixpoint below reaches every cell, so skip it (the CPU row loop's fast
  // words, kernels/normals_pca_rows.cpp). The moves are the fixpoint's own: right from column
  // lc needs e[0] at lc, left needs e[3] at lc, down from row lr needs e[2] at lr, up e[5].
  const uint right_bits = (full >> 1u) & ~((1u << uint(half_w)) - 1u);  // half_w .. w - 2
  const uint left_bits = ((1u << uint(half_w + 1)) - 1u) & ~1u;         // 1 .. half_w
  const uint centre = 1u << uint(half_w);
  bool all_reached = true;
  for (int lr = 0; lr < w; ++lr) {
    all_reached = all_reached && (e[0][lr] & right_bits) == right_bits &&
                  (e[3][lr] & left_bits) == left_bits;
    if (lr > half_w) all_reached = all_reached && (e[2][lr - 1] & centre) != 0u;
    if (lr < half_w) all_reached = all_reached && (e[5][lr + 1] & centre) != 0u;
  }
  if (all_reached) {
    for (int lr = 0; lr < w; ++lr) reach[lr] = full;
    return;
  }
  reach[half_w] = centre;
  for (int sweep = 0; sweep < w * w; ++sweep) {
    bool changed = false;
    for (int lr = 0; lr < w; ++lr) {
      uint x = reach[lr];
      x |= (reach[lr] & e[0][lr]) << 1u;
      x |= (reach[lr] & e[3][lr]) >> 1u;
      if (lr > 0) {
        x |= reach[lr - 1] & e[2][lr - 1];
        x |= (reach[lr - 1] & e[1][lr - 1]) << 1u;
      }
      if (lr + 1 < w) {
        x |= reach[lr + 1] & e[5][lr + 1];
        x |= (reach[lr + 1] & e[4][lr + 1]) >> 1u;
      }
      x &= full;
      if (x != reach[lr]) changed = true;
      reach[lr] = x;
    }
    if (!changed) break;
  }
}

void normal_pca(uint r, uint c, out vec3 n_out, out float planarity_out) {
  n_out = vec3(nan_value(), nan_value(), nan_value());
  planarity_out = nan_value();
  const uint cols = prm.cols;
  const int w = int(prm.window), half_w = int(prm.window / 2u);
  uint reach[DUALMAP_PCA_MAX_WINDOW];
  pca_window_reach(r, c, reach);
  uint count = 0u;
  for (int lr = 0; lr < w; ++lr) count = count + uint(bitCount(reach[lr]));
  if (count < prm.min_points) return;
  const vec3 p = load_point(r * cols + c);
  precise vec3 s = vec3(0.0, 0.0, 0.0);
  precise float a00 = 0.0, a01 = 0.0, a02 = 0.0, a11 = 0.0, a12 = 0.0, a22 = 0.0;
  for (int lr = 0; lr < w; ++lr) {
    if (reach[lr] == 0u) continue;
    const uint row = uint(int(r) + lr - half_w) * cols;
    for (int lc = 0; lc < w; ++lc) {
      if (((reach[lr] >> uint(lc)) & 1u) == 0u) continue;
      precise vec3 d = load_point(row + uint(int(c) + lc - half_w)) - p;
      s = s + d;
      a00 = a00 + d.x * d.x;
      a01 = a01 + d.x * d.y;
      a02 = a02 + d.x * d.z;
      a11 = a11 + d.y * d.y;
      a12 = a12 + d.y * d.z;
      a22 = a22 + d.z * d.z;
    }
  }
  precise vec3 mean = s * (1.0 / float(count));
  a00 = a00 - mean.x * s.x;
  a01 = a01 - mean.x * s.y;
  a02 = a02 - mean.x * s.z;
  a11 = a11 - mean.y * s.y;
  a12 = a12 - mean.y * s.z;
  a22 = a22 - mean.z * s.z;
  // Scale to max |entry| = 1 so the closed form neither under- nor overflows.
  const float big = max_of(max_of(max_of(abs(a00), abs(a11)), max_of(abs(a22), abs(a01))),
                           max_of(abs(a02), abs(a12)));
  if (!(big > 0.0) || !(big < 3.0e38)) return;
  precise float sc = 1.0 / big;
  precise Sym3 m = Sym3(a00 * sc, a01 * sc, a02 * sc, a11 * sc, a12 * sc, a22 * sc);
  const vec3 ev = sym3_eigenvalues(m);
  if (!(ev.y > 1.0e-5 * ev.z)) return;  // collinear (rank <= 1): no plane
  const vec3 n = sym3_eigenvector(m, ev.x);
  if (!(dot3(n, n) > 0.0)) return;
  n_out = orient_toward(n, p, vec3(prm.origin_x, prm.origin_y, prm.origin_z));
  precise float l0 = max_of(ev.x, 0.0);
  precise float pl = l0 / (l0 + ev.y + ev.z);
  planarity_out = pl;
}

void main() {
  const uint i = DUALMAP_ITEM_INDEX();
  if (i >= prm.rows * prm.cols) return;
  const uint r = i / prm.cols, c = i % prm.cols;
  vec3 n;
  float pl;
  const vec3 p = load_point(i);
  if (!all_finite(p)) {
    n = vec3(nan_value(), nan_value(), nan_value());
    pl = nan_value();
  } else if (DUALMAP_VARIANT == DUALMAP_NORMALS_PCA) {  // = prm.method
    normal_pca(r, c, n, pl);
  } else {
    normal_triangle(r, c, p, n, pl);
  }
  normal[3u * i] = n.x;
  normal[3u * i + 1u] = n.y;
  normal[3u * i + 2u] = n.z;
  planarity[i] = pl;
}
