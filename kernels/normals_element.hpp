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

/// One triangle's share of the Triangle-method sums at a vertex: its cross product t
/// (twice the area times the unit normal) and unit normal t / |t| when it is valid (flag set)
/// and |t| > 0, zeros otherwise; count 1 or 0. Adding zeros leaves the sums bit-identical to
/// skipping the triangle (the sums start at +0 and never become -0).
struct TriangleWeight {
  vec3 t;
  vec3 unit;
  float count;
};

inline TriangleWeight triangle_weight(vec3 t, bool valid) {
  const float len = length(t);
  const bool ok = valid && len > 0.0f;
  const vec3 unit = t * (1.0f / len);
  const vec3 zero = {0.0f, 0.0f, 0.0f};
  TriangleWeight w;
  w.t = ok ? t : zero;
  w.unit = ok ? unit : zero;
  w.count = ok ? 1.0f : 0.0f;
  return w;
}

/// The sums of the Triangle method, accumulated in a fixed order.
struct TriangleSums {
  vec3 sum;
  vec3 sum_unit;
  float count;
};

inline TriangleSums triangle_sums_zero() {
  TriangleSums s;
  s.sum = {0.0f, 0.0f, 0.0f};
  s.sum_unit = {0.0f, 0.0f, 0.0f};
  s.count = 0.0f;
  return s;
}

inline TriangleSums triangle_sums_add(TriangleSums s, TriangleWeight w) {
  s.sum = s.sum + w.t;
  s.sum_unit = s.sum_unit + w.unit;
  s.count = s.count + w.count;
  return s;
}

/// Triangle-method normal of vertex p from its sums: normalised sum oriented toward the
/// sensor, planarity = 1 - |mean of the incident unit normals| (0 on a plane). An invalid
/// vertex (valid_p false), no valid incident triangle or a zero sum: n and planarity NaN.
inline void normal_from_sums(TriangleSums s, vec3 p, bool valid_p, vec3 origin, vec3& n_out,
                             float& planarity_out) {
  const float len = length(s.sum);
  const bool ok = valid_p & (s.count > 0.0f) & (len > 0.0f);  // GLSL: && (mesh_element.hpp)
  const vec3 n = orient_toward(s.sum * (1.0f / len), p, origin);
  const float pl = 1.0f - length(s.sum_unit) / s.count;
  const vec3 nan3 = {nan_value(), nan_value(), nan_value()};
  n_out = ok ? n : nan3;
  planarity_out = ok ? pl : nan_value();
}

/// Triangle method at vertex (r, c): normalised sum of the area-weighted normals of the up to
/// six valid incident triangles, in this order: cells (r,c) upper and lower, (r,c-1) upper,
/// (r-1,c) lower, (r-1,c-1) upper and lower (triangle_weight, normal_from_sums). Cells in the
/// last row or column never count. The CPU loops (kernels/mesh_rows.hpp) compute each
/// triangle's weight once per cell and add the same six in the same order.
inline void normal_triangle(const float* xyz, const uint8_t* tri, uint r, uint c,
                            NormalParamsGpu prm, vec3& n_out, float& planarity_out) {
  const uint cols = prm.cols;
  // (cell row, cell col, triangle) of the six triangles that may contain (r, c).
  const int cell_dr[6] = {0, 0, 0, -1, -1, -1};
  const int cell_dc[6] = {0, 0, -1, 0, -1, -1};
  const uint cell_tri[6] = {kMeshTriUpper, kMeshTriLower, kMeshTriUpper, kMeshTriLower,
                            kMeshTriUpper, kMeshTriLower};
  TriangleSums s = triangle_sums_zero();
  for (int k = 0; k < 6; ++k) {
    const int cr = int(r) + cell_dr[k], cc = int(c) + cell_dc[k];
    if (cr < 0 || cc < 0 || uint(cr) + 1u >= prm.rows || uint(cc) + 1u >= cols) continue;
    const bool valid = (uint(tri[uint(cr) * cols + uint(cc)]) & cell_tri[k]) != 0u;
    const vec3 t = cell_triangle_cross(xyz, cols, uint(cr), uint(cc), cell_tri[k] == kMeshTriUpper);
    s = triangle_sums_add(s, triangle_weight(t, valid));
  }
  const vec3 p = load_point(xyz, r * cols + c);
  normal_from_sums(s, p, all_finite(p), vec3{prm.origin_x, prm.origin_y, prm.origin_z}, n_out,
                   planarity_out);
}

/// PCA method at vertex (r, c): the window x window cells centred on it, restricted to the
/// vertices reachable from (r, c) through valid mesh edges (Mesh::nbr) without leaving the
/// window (breadth-first search in a fixed queue). With at least prm.min_points of them, n is
/// the eigenvector of the smallest eigenvalue of their covariance (closed form,
/// eigen3_element.hpp), oriented toward the sensor; planarity = l0 / (l0 + l1 + l2) (surface
/// variation, 0 on a plane). Too few points or a degenerate (collinear) set: NaN.
inline void normal_pca(const float* xyz, const uint8_t* nbr, uint r, uint c, NormalParamsGpu prm,
                       vec3& n_out, float& planarity_out) {
  n_out = {nan_value(), nan_value(), nan_value()};
  planarity_out = nan_value();
  const uint cols = prm.cols;
  const int w = int(prm.window), half = int(prm.window / 2u);
  const int dr[6] = {0, 1, 1, 0, -1, -1};  // kNeighbourOffsets, bit order of Mesh::nbr
  const int dc[6] = {1, 1, 0, -1, -1, 0};
  uint queue[DUALMAP_PCA_MAX_CELLS];  // window-local cell index (lr * w + lc), BFS order
  uint visited[3] = {0u, 0u, 0u};     // bit per window-local cell
  uint head = 0u, tail = 0u;
  const uint centre = uint(half * w + half);
  queue[tail] = centre;
  tail = tail + 1u;
  visited[centre / 32u] |= 1u << (centre % 32u);
  while (head < tail) {
    const uint cur = queue[head];
    head = head + 1u;
    const int lr = int(cur) / w, lc = int(cur) % w;
    const uint bits = nbr[uint(int(r) + lr - half) * cols + uint(int(c) + lc - half)];
    for (int k = 0; k < 6; ++k) {
      if ((bits & (1u << uint(k))) == 0u) continue;
      const int nr = lr + dr[k], nc = lc + dc[k];
      if (nr < 0 || nc < 0 || nr >= w || nc >= w) continue;
      const uint li = uint(nr * w + nc);
      if ((visited[li / 32u] & (1u << (li % 32u))) != 0u) continue;
      visited[li / 32u] |= 1u << (li % 32u);
      queue[tail] = li;
      tail = tail + 1u;
    }
  }
  if (tail < prm.min_points) return;
  // Two-pass covariance of the points relative to the centre (keeps +-1e6 coordinates exact).
  const vec3 p = load_point(xyz, r * cols + c);
  vec3 mean = {0.0f, 0.0f, 0.0f};
  for (uint k = 0u; k < tail; ++k) {
    const int lr = int(queue[k]) / w, lc = int(queue[k]) % w;
    mean = mean + (load_point(xyz, uint(int(r) + lr - half) * cols + uint(int(c) + lc - half)) - p);
  }
  mean = mean * (1.0f / float(tail));
  Sym3 m = {0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f};
  for (uint k = 0u; k < tail; ++k) {
    const int lr = int(queue[k]) / w, lc = int(queue[k]) % w;
    const vec3 d =
        load_point(xyz, uint(int(r) + lr - half) * cols + uint(int(c) + lc - half)) - p - mean;
    m.a00 = m.a00 + d.x * d.x;
    m.a01 = m.a01 + d.x * d.y;
    m.a02 = m.a02 + d.x * d.z;
    m.a11 = m.a11 + d.y * d.y;
    m.a12 = m.a12 + d.y * d.z;
    m.a22 = m.a22 + d.z * d.z;
  }
  // Scale to max |entry| = 1 so the closed form neither under- nor overflows.
  const float big = std::fmax(std::fmax(std::fmax(std::fabs(m.a00), std::fabs(m.a11)),
                                        std::fmax(std::fabs(m.a22), std::fabs(m.a01))),
                              std::fmax(std::fabs(m.a02), std::fabs(m.a12)));
  if (!(big > 0.0f) || !(big < 3.0e38f)) return;
  const float s = 1.0f / big;
  m = Sym3{m.a00 * s, m.a01 * s, m.a02 * s, m.a11 * s, m.a12 * s, m.a22 * s};
  const vec3 ev = sym3_eigenvalues(m);
  if (!(ev.y > 1.0e-5f * ev.z)) return;  // collinear (rank <= 1): no plane
  const vec3 n = sym3_eigenvector(m, ev.x);
  if (!(dot(n, n) > 0.0f)) return;
  n_out = orient_toward(n, p, vec3{prm.origin_x, prm.origin_y, prm.origin_z});
  const float l0 = std::fmax(ev.x, 0.0f);
  planarity_out = l0 / (l0 + ev.y + ev.z);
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
