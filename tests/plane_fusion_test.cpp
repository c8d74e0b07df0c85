// Plane fusion geometry: the gap between convex outlines against dense sampling and analytic
// cases (a case whose bounding boxes overlap while the polygons are apart included).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "host/dualmap/plane_fusion.hpp"

namespace dualmap {
namespace {

using Poly = std::vector<Eigen::Vector2d>;

/// Points of the polygon (boundary and interior) on a fine grid, for the brute-force gap.
std::vector<Eigen::Vector2d> samples(const Poly& p, double step) {
  std::vector<Eigen::Vector2d> out;
  for (size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector2d a = p[i], b = p[(i + 1) % p.size()];
    const int k = std::max(1, static_cast<int>((b - a).norm() / step));
    for (int j = 0; j < k; ++j) out.push_back(a + (b - a) * (static_cast<double>(j) / k));
  }
  return out;
}

Poly hull2d(std::vector<Eigen::Vector3d> pts) {
  const Plane xy{Eigen::Vector3d::UnitZ(), 0.0};
  Poly out;
  Eigen::Vector3d u, v;
  plane_basis(xy.n, u, v);
  for (const auto& p : plane_hull(xy, pts)) out.emplace_back(u.dot(p), v.dot(p));
  return out;
}

TEST(PlaneFusion, ConvexGapAnalyticCases) {
  const Poly square = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  const Poly right = {{1.3, 0.2}, {2, 0.2}, {2, 0.8}, {1.3, 0.8}};
  EXPECT_NEAR(convex_polygon_gap(square, right), 0.3, 1e-12);
  const Poly overlapping = {{0.5, 0.5}, {2, 0.5}, {2, 2}};
  EXPECT_EQ(convex_polygon_gap(square, overlapping), 0.0);
  const Poly inside = {{0.4, 0.4}, {0.6, 0.4}, {0.5, 0.6}};
  EXPECT_EQ(convex_polygon_gap(square, inside), 0.0);
  EXPECT_EQ(convex_polygon_gap(inside, square), 0.0);
  // Bounding boxes overlap, polygons do not: two triangles across the diagonal x + y = 1.3.
  const Poly lower = {{0, 0}, {1, 0}, {0, 1}};
  const Poly upper = {{1, 1}, {0.6, 1}, {1, 0.6}};
  EXPECT_NEAR(convex_polygon_gap(lower, upper), 0.6 / std::sqrt(2.0), 1e-12);
  // Degenerate: a point and a segment.
  EXPECT_NEAR(convex_polygon_gap(square, Poly{{3, 0.5}}), 2.0, 1e-12);
  EXPECT_NEAR(convex_polygon_gap(Poly{{-1, -1}, {-1, 2}}, square), 1.0, 1e-12);
  EXPECT_TRUE(std::isinf(convex_polygon_gap(square, Poly{})));
}

TEST(PlaneFusion, ConvexGapMatchesDenseSampling) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double step = 0.002;
  for (int t = 0; t < 60; ++t) {
    std::vector<Eigen::Vector3d> pa, pb;
    const double ox = 1.6 * u(rng) - 0.3, oy = 1.6 * u(rng) - 0.3;
    for (int i = 0; i < 8; ++i) {
      pa.emplace_back(u(rng), u(rng), 0.0);
      pb.emplace_back(ox + 0.7 * u(rng), oy + 0.7 * u(rng), 0.0);
    }
    const Poly a = hull2d(pa), b = hull2d(pb);
    const double gap = convex_polygon_gap(a, b);
    double brute = 1e300;
    for (const auto& p : samples(a, step))
      for (const auto& q : samples(b, step)) brute = std::min(brute, (p - q).norm());
    // Sampling only the boundaries: brute is the gap when apart, and small (< step) when the
    // boundaries cross; containment gives gap 0 with boundaries apart.
    if (gap > 0) {
      EXPECT_NEAR(gap, brute, 2 * step) << "case " << t;
    } else {
      bool contained = true;
      for (const auto& p : b) contained = contained && convex_polygon_gap(a, Poly{p}) == 0.0;
      bool contained_ba = true;
      for (const auto& p : a) contained_ba = contained_ba && convex_polygon_gap(b, Poly{p}) == 0.0;
      EXPECT_TRUE(brute < 2 * step || contained || contained_ba) << "case " << t;
    }
  }
}

TEST(PlaneFusion, OutlineGapUsesEveryPart) {
  const Plane floor{Eigen::Vector3d::UnitZ(), 0.0};
  const std::vector<Eigen::Vector3d> hull = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  std::vector<std::vector<Eigen::Vector3d>> parts;
  EXPECT_TRUE(std::isinf(outline_gap(floor, hull, parts)));
  parts.push_back({{3, 0, 0.01}, {4, 0, 0.01}, {4, 1, 0.01}});
  EXPECT_NEAR(outline_gap(floor, hull, parts), 2.0, 1e-9);
  parts.push_back({{1.1, 0.2, -0.02}, {2, 0.2, -0.02}, {2, 0.9, -0.02}});
  EXPECT_NEAR(outline_gap(floor, hull, parts), 0.1, 1e-9);
}

}  // namespace
}  // namespace dualmap
