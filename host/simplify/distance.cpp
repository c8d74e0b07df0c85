// One-sided Hausdorff distance from the segment vertices to a planar mesh, per segment, with a
// uniform grid over each segment's plane to find nearby triangles.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "host/core/error.hpp"
#include "host/simplify/simplify.hpp"

namespace dualmap {
namespace {

using V3 = Eigen::Vector3d;

/// Distance from p to triangle abc (Ericson, Real-Time Collision Detection, 5.1.5).
double point_triangle_distance(const V3& p, const V3& a, const V3& b, const V3& c) {
  const V3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return (p - a).norm();
  const V3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return (p - b).norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + d1 / (d1 - d3) * ab)).norm();
  const V3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return (p - c).norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + d2 / (d2 - d6) * ac)).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return (p - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b))).norm();
  const double den = 1.0 / (va + vb + vc);
  return (p - (a + ab * (vb * den) + ac * (vc * den))).norm();
}

}  // namespace

SurfaceDistance distance_to_planar_mesh(const Mesh& mesh, const Segmentation& seg,
                                        const std::vector<float>& points, const PlanarMesh& pm,
                                        double limit) {
  const size_t n = static_cast<size_t>(mesh.rows) * static_cast<size_t>(mesh.cols);
  if (seg.label.size() != n || points.size() != 3 * n)
    throw Error("simplify", "segmentation, mesh and point sizes disagree");
  const int count = seg.segment_count();
  // Vertices that the unsimplified planar surface has: corners of a segment triangle that
  // has an area at `points` (height >= 1e-6 m, as MeshBuilder keeps). A vertex whose every
  // segment triangle is flat (a one-triangle-wide spike that refinement folded onto an
  // intersection line) bounds no surface; it is counted in `flat` and not measured.
  std::vector<char> on_surface(n, 0), on_flat(n, 0);
  auto has_area = [&](size_t a, size_t b, size_t c) {
    auto p = [&](size_t g) {
      return Eigen::Vector3d(points[3 * g], points[3 * g + 1], points[3 * g + 2]);
    };
    const Eigen::Vector3d pa = p(a), pb = p(b), pc = p(c);
    const double longest = std::max({(pb - pa).norm(), (pc - pa).norm(), (pc - pb).norm()});
    return longest > 0 && (pb - pa).cross(pc - pa).norm() / longest >= 1e-8;
  };
  for (int r = 0; r + 1 < mesh.rows; ++r)
    for (int c = 0; c + 1 < mesh.cols; ++c) {
      const size_t a = static_cast<size_t>(r) * mesh.cols + c, cols = mesh.cols;
      const int32_t k = seg.label[a];
      for (uint8_t t : {kTriUpper, kTriLower}) {
        if (!simplify_detail::triangle_in_segment(mesh, seg.label, a, t, k)) continue;
        const size_t b = t == kTriUpper ? a + 1 : a + cols, d = a + cols + 1;
        std::vector<char>& mark = has_area(a, b, d) ? on_surface : on_flat;
        mark[a] = mark[b] = mark[d] = 1;
      }
    }
  SurfaceDistance out;
  for (size_t i = 0; i < n; ++i) out.flat += on_flat[i] && !on_surface[i];
  std::vector<std::vector<uint32_t>> tris_of(count + 1), points_of(count + 1);
  for (size_t t = 0; t < pm.segment.size(); ++t)
    if (pm.segment[t] > 0 && pm.segment[t] <= count) tris_of[pm.segment[t]].push_back(t);
  for (size_t i = 0; i < n; ++i)
    if (on_surface[i]) points_of[seg.label[i]].push_back(static_cast<uint32_t>(i));
  auto vtx = [&](uint32_t v) { return V3(pm.xyz[3 * v], pm.xyz[3 * v + 1], pm.xyz[3 * v + 2]); };
  double sum = 0;
  for (int k = 1; k <= count; ++k) {
    if (points_of[k].empty()) continue;
    const std::vector<uint32_t>& tl = tris_of[k];
    const V3 nrm = seg.planes[k - 1].n, u = nrm.unitOrthogonal(), w = nrm.cross(u);
    // Bins over the plane, ~4 triangles each.
    double u0 = INFINITY, u1 = -INFINITY, w0 = INFINITY, w1 = -INFINITY;
    for (uint32_t t : tl)
      for (int j = 0; j < 3; ++j) {
        const V3 p = vtx(pm.tri[3 * t + j]);
        u0 = std::min(u0, p.dot(u)), u1 = std::max(u1, p.dot(u));
        w0 = std::min(w0, p.dot(w)), w1 = std::max(w1, p.dot(w));
      }
    const int side = std::clamp(static_cast<int>(std::sqrt(tl.size() / 4.0)), 1, 256);
    const double cu = std::max((u1 - u0) / side, 1e-6), cw = std::max((w1 - w0) / side, 1e-6);
    std::vector<std::vector<uint32_t>> bins(static_cast<size_t>(side) * side);
    auto bin_u = [&](double x) { return std::clamp(static_cast<int>((x - u0) / cu), 0, side - 1); };
    auto bin_w = [&](double x) { return std::clamp(static_cast<int>((x - w0) / cw), 0, side - 1); };
    for (uint32_t t : tl) {
      double a0 = INFINITY, a1 = -INFINITY, b0 = INFINITY, b1 = -INFINITY;
      for (int j = 0; j < 3; ++j) {
        const V3 p = vtx(pm.tri[3 * t + j]);
        a0 = std::min(a0, p.dot(u)), a1 = std::max(a1, p.dot(u));
        b0 = std::min(b0, p.dot(w)), b1 = std::max(b1, p.dot(w));
      }
      for (int bu = bin_u(a0); bu <= bin_u(a1); ++bu)
        for (int bw = bin_w(b0); bw <= bin_w(b1); ++bw) bins[bu * side + bw].push_back(t);
    }
    auto tri_dist = [&](uint32_t t, const V3& p) {
      return point_triangle_distance(p, vtx(pm.tri[3 * t]), vtx(pm.tri[3 * t + 1]),
                                     vtx(pm.tri[3 * t + 2]));
    };
    for (uint32_t i : points_of[k]) {
      const V3 p(points[3 * i], points[3 * i + 1], points[3 * i + 2]);
      const double pu = p.dot(u), pw = p.dot(w);
      // The point's own bin first; then only the bins within the distance found so far (at
      // most `limit`) of the point: every triangle nearer than that is in one of them.
      double best = INFINITY;
      const int bu = bin_u(pu), bw = bin_w(pw);
      for (uint32_t t : bins[bu * side + bw]) best = std::min(best, tri_dist(t, p));
      const double reach = std::min(best, limit);
      for (int a = bin_u(pu - reach); a <= bin_u(pu + reach); ++a)
        for (int b = bin_w(pw - reach); b <= bin_w(pw + reach); ++b)
          if (a != bu || b != bw)
            for (uint32_t t : bins[a * side + b]) best = std::min(best, tri_dist(t, p));
      if (!(best <= limit))  // not found near: the exact minimum over the whole segment
        for (uint32_t t : tl) best = std::min(best, tri_dist(t, p));
      out.max = std::max(out.max, best);
      sum += best;
      ++out.points;
      out.beyond += best > limit;
    }
  }
  out.mean = out.points ? sum / static_cast<double>(out.points) : 0.0;
  return out;
}

}  // namespace dualmap
