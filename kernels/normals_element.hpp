#pragma once
// Element functions of kernel "normals", in the C++ subset that GLSL mirrors
// (shaders/normals.comp ports them line by line; buffers become SSBO globals, `vec3&` out
// parameters become `out vec3`, uint8_t flags become uints). See kernels/normals.hpp.
#include "kernels/eigen3_element.hpp"
#include "kernels/mesh_element.hpp"

namespace dualmap::gpu {

/// Area-weighted normal (twice the area times the unit normal) of triangle `upper` or lower of
/// cell (r, c), wound so that every triangle of the grid points along cross(d/dcol, d/drow).
inline vec3 cell_triangle_cross(const float* xyz, uint cols, uint r, uint c, bool upper) {
  const vec3 a = load_point(xyz, r * cols + c);
  const vec3 d = load_point(xyz, (r + 1u) * cols + c + 1u);
  if (upper) {
    const vec3 b = load_point(xyz, r * cols + c + 1u);
    return cross(b - a, d - a);
  }
  const vec3 b = load_point(xyz, (r + 1u) * cols + c);
  return cross(d - a, b - a);
}

/// Flips n to face the sensor: dot(n, origin - p) >= 0.
inline vec3 orient_toward(vec3 n, vec3 p, vec3 origin) {
  return dot(n, origin - p) < 0.0f ? -n : n;
}

/// max(a, b) by one comparison (GLSL: the same ternary; `a > b ? a : b` is also what
/// the x86 max instructions compute, NaN operands included).
inline float max_of(float a, float b) { return a > b ? a : b; }

/// One triangle's share of the Triangle-method sums at a vertex: its cross product t (twice
/// the area times the unit normal) and its length |t| (twice the area) when it is valid (flag
/// set), zeros otherwise. Also the type of a partial sum of such shares. (A valid triangle has
/// finite corners: mesh_cell_eval's edge test fails on any other. A degenerate one, t = 0,
/// adds nothing either way.)
struct TriangleWeight {
  vec3 t;
  float area;  ///< |t|: twice the triangle's area
};

inline TriangleWeight triangle_weight(vec3 t, bool valid) {
  const vec3 zero = {0.0f, 0.0f, 0.0f};
  TriangleWeight w;
  w.t = valid ? t : zero;
  w.area = length(w.t);  // 0 for an invalid triangle
  return w;
}

/// Component-wise a + b of two shares (or partial sums).
inline TriangleWeight triangle_weight_add(TriangleWeight a, TriangleWeight b) {
  TriangleWeight s;
  s.t = a.t + b.t;
  s.area = a.area + b.area;
  return s;
}

/// The six-term sum at vertex (r, c) of the shares of its incident triangles: w0 upper and
/// w1 lower of cell (r, c), w2 upper of cell (r, c-1) (the cell row below the vertex), w3
/// lower of cell (r-1, c), w4 upper and w5 lower of cell (r-1, c-1) (the row above), grouped
/// as ((w0 + w1) + w2) + (w3 + (w4 + w5)). The grouping is the one the CPU row loops
/// (kernels/mesh_rows.cpp, normals_rows_avx512.cpp) share between neighbours: each cell's
/// pair sum w_up + w_lo once, the "below" part of a vertex from its own cell row, the "above"
/// part of the vertex under it stored once per cell row; every twin adds in this order.
inline TriangleWeight triangle_six_sum(TriangleWeight w0, TriangleWeight w1, TriangleWeight w2,
                                       TriangleWeight w3, TriangleWeight w4, TriangleWeight w5) {
  const TriangleWeight below = triangle_weight_add(triangle_weight_add(w0, w1), w2);
  const TriangleWeight above = triangle_weight_add(w3, triangle_weight_add(w4, w5));
  return triangle_weight_add(below, above);
}

/// Triangle-method normal of vertex p from its sum s: normalised s.t oriented toward the
/// sensor; planarity = 1 - |s.t| / s.area = 1 - |sum of A_i n_i| / sum of A_i, the
/// area-weighted spread of the incident unit normals n_i (0 when they agree, at most 1;
/// clamped at 0 against rounding). One division serves both quotients: with
/// q = 1 / (|s.t| s.area), 1 / |s.t| = s.area q and |s.t| / s.area = |s.t|^2 q. No valid
/// incident triangle (s.area = 0), a zero sum, or |s.t| s.area outside the float range (q
/// zero or infinite: |s.t| s.area above ~3e38 or below ~3e-39, i.e. incident triangles of
/// twice-areas over ~1e19 or under ~5e-20 square metres, which no scan's mesh has): n and
/// planarity NaN. p needs no test of its own: a vertex with a valid incident
/// triangle is one of its finite corners (triangle_weight).
inline void normal_from_sums(TriangleWeight s, vec3 p, vec3 origin, vec3& n_out,
                             float& planarity_out) {
  const float ss = dot(s.t, s.t);
  const float len = std::sqrt(ss);  // GLSL: sqrt
  const float q = 1.0f / (len * s.area);
  const bool ok = (q > 0.0f) & (q <= kFloatMax);  // GLSL: && (mesh_element.hpp)
  const vec3 n = orient_toward(s.t, p, origin) * (s.area * q);
  const float pl = max_of(1.0f - ss * q, 0.0f);
  const vec3 nan3 = {nan_value(), nan_value(), nan_value()};
  n_out = ok ? n : nan3;
  planarity_out = ok ? pl : nan_value();
}

/// The share of triangle `upper` or lower of cell (cr, cc): zero outside the grid's cells
/// (rows 0..rows-2, columns 0..cols-2), as the row loops' zero cells.
inline TriangleWeight cell_share(const float* xyz, const uint8_t* tri, int cr, int cc,
                                 NormalParamsGpu prm, bool upper) {
  const TriangleWeight none = {{0.0f, 0.0f, 0.0f}, 0.0f};
  if (cr < 0 || cc < 0 || uint(cr) + 1u >= prm.rows || uint(cc) + 1u >= prm.cols) return none;
  const uint flag = upper ? kMeshTriUpper : kMeshTriLower;
  const bool valid = (uint(tri[uint(cr) * prm.cols + uint(cc)]) & flag) != 0u;
  return triangle_weight(cell_triangle_cross(xyz, prm.cols, uint(cr), uint(cc), upper), valid);
}

/// Triangle method at vertex (r, c): normalised sum of the area-weighted normals of the up to
/// six valid incident triangles (triangle_six_sum's order), normal_from_sums. Cells in the
/// last row or column never count.
inline void normal_triangle(const float* xyz, const uint8_t* tri, uint r, uint c,
                            NormalParamsGpu prm, vec3& n_out, float& planarity_out) {
  const int ir = int(r), ic = int(c);
  const TriangleWeight s = triangle_six_sum(
      cell_share(xyz, tri, ir, ic, prm, true), cell_share(xyz, tri, ir, ic, prm, false),
      cell_share(xyz, tri, ir, ic - 1, prm, true), cell_share(xyz, tri, ir - 1, ic, prm, false),
      cell_share(xyz, tri, ir - 1, ic - 1, prm, true),
      cell_share(xyz, tri, ir - 1, ic - 1, prm, false));
  const vec3 p = load_point(xyz, r * prm.cols + c);
  normal_from_sums(s, p, vec3{prm.origin_x, prm.origin_y, prm.origin_z}, n_out, planarity_out);
}


/// The fixpoint of pca_window_reach: the cells of the w x w window reachable from its centre
/// along the edges e[k][lr] (bit lc: cell (lr, lc) has edge k), one word per window row, each
/// edge direction a shift. Shared with the CPU row loop (kernels/normals_pca_rows.hpp).
inline void pca_reach_from_edges(const uint e[6][DUALMAP_PCA_MAX_WINDOW], int w,
                                 uint reach[DUALMAP_PCA_MAX_WINDOW]) {
  const int half = w / 2;
  const uint full = (1u << uint(w)) - 1u;
  for (int lr = 0; lr < w; ++lr) reach[lr] = 0u;
  reach[half] = 1u << uint(half);
  for (int sweep = 0; sweep < w * w; ++sweep) {
    bool changed = false;
    for (int lr = 0; lr < w; ++lr) {
      uint x = reach[lr];
      x |= (reach[lr] & e[0][lr]) << 1u;  // (0, +1)
      x |= (reach[lr] & e[3][lr]) >> 1u;  // (0, -1)
      if (lr > 0) {
        x |= reach[lr - 1] & e[2][lr - 1];          // (+1, 0) from the row above
        x |= (reach[lr - 1] & e[1][lr - 1]) << 1u;  // (+1, +1)
      }
      if (lr + 1 < w) {
        x |= reach[lr + 1] & e[5][lr + 1];          // (-1, 0) from the row below
        x |= (reach[lr + 1] & e[4][lr + 1]) >> 1u;  // (-1, -1)
      }
      x &= full;
      if (x != reach[lr]) changed = true;
      reach[lr] = x;
    }
    if (!changed) break;
  }
}

/// The cells of the window x window window centred on (r, c) that are reachable from the
/// centre through valid mesh edges (Mesh::nbr, bit order of kNeighbourOffsets) without leaving
/// the window: bit lc of reach[lr] for window-local row lr and column lc. The same set a
/// breadth-first search finds, computed as the fixpoint of a bit-parallel dilation: one word
/// per window row, each edge direction a shift (no queue, no division). Cells outside the
/// grid have no edges.
inline void pca_window_reach(const uint8_t* nbr, uint r, uint c, NormalParamsGpu prm,
                             uint reach[DUALMAP_PCA_MAX_WINDOW]) {
  const int w = int(prm.window), half = int(prm.window / 2u);
  uint e[6][DUALMAP_PCA_MAX_WINDOW];  // e[k][lr]: bit lc set when cell (lr, lc) has edge k
  for (int lr = 0; lr < w; ++lr) {
    uint e0 = 0u, e1 = 0u, e2 = 0u, e3 = 0u, e4 = 0u, e5 = 0u;
    const int gr = int(r) + lr - half;
    if (gr >= 0 && gr < int(prm.rows)) {
      for (int lc = 0; lc < w; ++lc) {
        const int gc = int(c) + lc - half;
        if (gc < 0 || gc >= int(prm.cols)) continue;
        const uint bits = nbr[uint(gr) * prm.cols + uint(gc)];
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
  pca_reach_from_edges(e, w, reach);
}

/// PCA eigen-solve from the sums over `count` window points of d = point - centre (s = sum d,
/// m = sum d d^T, in the window's row-major order): covariance C = m - mean s^T, scaled to
/// max |entry| = 1 so the closed form neither under- nor overflows, its eigenvalues ev
/// (ascending) and unit eigenvector n of the smallest. False (no normal) for a zero or
/// non-finite covariance, a collinear set (rank <= 1) or no unique direction.
inline bool pca_eigen(vec3 s, Sym3 m, uint count, vec3& n, vec3& ev) {
  const vec3 mean = s * (1.0f / float(count));
  m.a00 = m.a00 - mean.x * s.x;
  m.a01 = m.a01 - mean.x * s.y;
  m.a02 = m.a02 - mean.x * s.z;
  m.a11 = m.a11 - mean.y * s.y;
  m.a12 = m.a12 - mean.y * s.z;
  m.a22 = m.a22 - mean.z * s.z;
  const float big = max_of(max_of(max_of(std::fabs(m.a00), std::fabs(m.a11)),
                                  max_of(std::fabs(m.a22), std::fabs(m.a01))),
                           max_of(std::fabs(m.a02), std::fabs(m.a12)));
  if (!(big > 0.0f) || !(big < 3.0e38f)) return false;
  const float sc = 1.0f / big;
  m = Sym3{m.a00 * sc, m.a01 * sc, m.a02 * sc, m.a11 * sc, m.a12 * sc, m.a22 * sc};
  ev = sym3_eigenvalues(m);
  if (!(ev.y > 1.0e-5f * ev.z)) return false;  // collinear (rank <= 1): no plane
  n = sym3_eigenvector(m, ev.x);
  return dot(n, n) > 0.0f;
}

/// The PCA normal at vertex p from pca_eigen's n and ev: n oriented toward the sensor and
/// planarity l0 / (l0 + l1 + l2).
inline void pca_finish(vec3 n, vec3 ev, vec3 p, NormalParamsGpu prm, vec3& n_out,
                       float& planarity_out) {
  n_out = orient_toward(n, p, vec3{prm.origin_x, prm.origin_y, prm.origin_z});
  const float l0 = max_of(ev.x, 0.0f);
  planarity_out = l0 / (l0 + ev.y + ev.z);
}

/// The end of the PCA method at vertex p from the window sums (pca_eigen, pca_finish), or NaN.
/// Shared by normal_pca and the CPU row loop (kernels/normals_pca_rows.hpp), so both give the
/// same bits.
inline void pca_normal_from_sums(vec3 s, Sym3 m, uint count, vec3 p, NormalParamsGpu prm,
                                 vec3& n_out, float& planarity_out) {
  n_out = {nan_value(), nan_value(), nan_value()};
  planarity_out = nan_value();
  vec3 n, ev;
  if (pca_eigen(s, m, count, n, ev)) pca_finish(n, ev, p, prm, n_out, planarity_out);
}

/// PCA method at vertex (r, c): the window x window cells centred on it, restricted to the
/// vertices mesh-connected to it inside the window (pca_window_reach). With at least
/// prm.min_points of them, n is the eigenvector of the smallest eigenvalue of their covariance
/// (closed form, eigen3_element.hpp), oriented toward the sensor; planarity = l0 / (l0 + l1 +
/// l2) (surface variation, 0 on a plane). Too few points or a degenerate (collinear) set: NaN.
/// Covariance in one pass over the window in row-major order, of d = point - centre (so
/// +-1e6 coordinates stay exact): C = sum d d^T - mean sum d^T.
inline void normal_pca(const float* xyz, const uint8_t* nbr, uint r, uint c, NormalParamsGpu prm,
                       vec3& n_out, float& planarity_out) {
  n_out = {nan_value(), nan_value(), nan_value()};
  planarity_out = nan_value();
  const uint cols = prm.cols;
  const int w = int(prm.window), half = int(prm.window / 2u);
  uint reach[DUALMAP_PCA_MAX_WINDOW];
  pca_window_reach(nbr, r, c, prm, reach);
  uint count = 0u;
  for (int lr = 0; lr < w; ++lr) count = count + uint(bit_count(reach[lr]));
  if (count < prm.min_points) return;
  const vec3 p = load_point(xyz, r * cols + c);
  vec3 s = {0.0f, 0.0f, 0.0f};
  Sym3 m = {0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f};
  for (int lr = 0; lr < w; ++lr) {
    if (reach[lr] == 0u) continue;
    const uint row = uint(int(r) + lr - half) * cols;
    for (int lc = 0; lc < w; ++lc) {
      if (((reach[lr] >> uint(lc)) & 1u) == 0u) continue;
      const vec3 d = load_point(xyz, row + uint(int(c) + lc - half)) - p;
      s = s + d;
      m.a00 = m.a00 + d.x * d.x;
      m.a01 = m.a01 + d.x * d.y;
      m.a02 = m.a02 + d.x * d.z;
      m.a11 = m.a11 + d.y * d.y;
      m.a12 = m.a12 + d.y * d.z;
      m.a22 = m.a22 + d.z * d.z;
    }
  }
  pca_normal_from_sums(s, m, count, p, prm, n_out, planarity_out);
}

/// Normal and planarity of vertex i = r * cols + c by prm.method; invalid vertex: NaN.
inline void normal_at(const float* xyz, const uint8_t* tri, const uint8_t* nbr, uint r, uint c,
                      NormalParamsGpu prm, vec3& n_out, float& planarity_out) {
  if (!all_finite(load_point(xyz, r * prm.cols + c))) {
    n_out = {nan_value(), nan_value(), nan_value()};
    planarity_out = nan_value();
  } else if (prm.method == DUALMAP_NORMALS_PCA) {
    normal_pca(xyz, nbr, r, c, prm, n_out, planarity_out);
  } else {
    normal_triangle(xyz, tri, r, c, prm, n_out, planarity_out);
  }
}

}  // namespace dualmap::gpu
