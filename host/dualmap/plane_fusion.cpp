#include "host/dualmap/plane_fusion.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

namespace dualmap {

namespace {

double cross2(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

double point_segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                              const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

/// True when the projections of a and b on the normal of some edge of `edges` are disjoint
/// (separating axis theorem; for 1-2 vertex polygons the axis set is completed by the caller).
bool separated_by_edges_of(const std::vector<Eigen::Vector2d>& edges,
                           const std::vector<Eigen::Vector2d>& a,
                           const std::vector<Eigen::Vector2d>& b) {
  const size_t m = edges.size();
  if (m < 2) return false;
  for (size_t i = 0; i < m; ++i) {
    const Eigen::Vector2d e = edges[(i + 1) % m] - edges[i];
    const Eigen::Vector2d axis(-e.y(), e.x());
    if (axis.squaredNorm() == 0) continue;
    double alo = 1e300, ahi = -1e300, blo = 1e300, bhi = -1e300;
    for (const auto& p : a) {
      alo = std::min(alo, axis.dot(p));
      ahi = std::max(ahi, axis.dot(p));
    }
    for (const auto& p : b) {
      blo = std::min(blo, axis.dot(p));
      bhi = std::max(bhi, axis.dot(p));
    }
    if (ahi < blo || bhi < alo) return true;
  }
  return false;
}

bool contains(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  if (poly.size() < 3) return false;
  bool pos = false, neg = false;
  for (size_t i = 0; i < poly.size(); ++i) {
    const double c = cross2(poly[i], poly[(i + 1) % poly.size()], p);
    pos = pos || c > 0;
    neg = neg || c < 0;
  }
  return !(pos && neg);
}

}  // namespace

double convex_polygon_gap(const std::vector<Eigen::Vector2d>& a,
                          const std::vector<Eigen::Vector2d>& b) {
  if (a.empty() || b.empty()) return std::numeric_limits<double>::infinity();
  // Overlap: no separating axis among the edge normals of either polygon, or one contains a
  // vertex of the other (this covers points and segments, whose own axes are incomplete).
  if (a.size() >= 3 && b.size() >= 3 && !separated_by_edges_of(a, a, b) &&
      !separated_by_edges_of(b, a, b))
    return 0.0;
  if (contains(a, b[0]) || contains(b, a[0])) return 0.0;
  // Disjoint (or degenerate): the gap is the smallest vertex-to-edge distance either way, unless
  // two edges cross (possible only for degenerate inputs, which the tests above miss).
  double best = std::numeric_limits<double>::infinity();
  auto edges_of = [](const std::vector<Eigen::Vector2d>& p, size_t i) {
    return std::make_pair(p[i], p[(i + 1) % p.size()]);
  };
  for (size_t i = 0; i < a.size(); ++i)
    for (size_t j = 0; j < b.size(); ++j) {
      const auto [a0, a1] = edges_of(a, i);
      const auto [b0, b1] = edges_of(b, j);
      const double d1 = cross2(a0, a1, b0), d2 = cross2(a0, a1, b1);
      const double d3 = cross2(b0, b1, a0), d4 = cross2(b0, b1, a1);
      if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0)))
        return 0.0;  // proper crossing
      best = std::min({best, point_segment_distance(b0, a0, a1), point_segment_distance(b1, a0, a1),
                       point_segment_distance(a0, b0, b1), point_segment_distance(a1, b0, b1)});
    }
  return best;
}

void plane_basis(const Eigen::Vector3d& n, Eigen::Vector3d& u, Eigen::Vector3d& v) {
  const Eigen::Vector3d a = std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  u = n.cross(a).normalized();
  v = n.cross(u);
}

std::vector<Eigen::Vector3d> plane_hull(const Plane& plane, const std::vector<Eigen::Vector3d>& pts) {
  if (pts.size() < 3) return pts;
  Eigen::Vector3d u, v;
  plane_basis(plane.n, u, v);
  std::vector<Eigen::Vector2d> q;
  q.reserve(pts.size());
  for (const auto& p : pts) q.emplace_back(u.dot(p), v.dot(p));
  std::sort(q.begin(), q.end(), [](const auto& a, const auto& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  std::vector<Eigen::Vector2d> h(2 * q.size());
  size_t k = 0;
  for (size_t i = 0; i < q.size(); ++i) {
    while (k >= 2 && cross2(h[k - 2], h[k - 1], q[i]) <= 0) --k;
    h[k++] = q[i];
  }
  for (size_t i = q.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross2(h[k - 2], h[k - 1], q[i - 1]) <= 0) --k;
    h[k++] = q[i - 1];
  }
  h.resize(k > 1 ? k - 1 : k);
  std::vector<Eigen::Vector3d> out;
  for (const auto& p : h) out.push_back(plane.n * plane.d + u * p.x() + v * p.y());
  return out;
}

double outline_gap(const Plane& plane, const std::vector<Eigen::Vector3d>& hull,
                   const std::vector<std::vector<Eigen::Vector3d>>& parts) {
  Eigen::Vector3d u, v;
  plane_basis(plane.n, u, v);
  auto project = [&](const std::vector<Eigen::Vector3d>& pts) {
    std::vector<Eigen::Vector2d> q;
    q.reserve(pts.size());
    for (const auto& p : pts) q.emplace_back(u.dot(p), v.dot(p));
    return q;
  };
  const std::vector<Eigen::Vector2d> h = project(hull);
  double best = std::numeric_limits<double>::infinity();
  for (const auto& part : parts) {
    best = std::min(best, convex_polygon_gap(h, project(part)));
    if (best == 0.0) break;
  }
  return best;
}

}  // namespace dualmap
