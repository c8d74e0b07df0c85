// Stages 6-7 (Przybylski & Putz §4): refinement onto planes and intersection lines, and the two
// simplification modes, on hand-made scenes with known geometry.
#include <gtest/gtest.h>

#include <cmath>

#include "host/core/error.hpp"
#include "host/seg/przybylski/neighbours.hpp"
#include "host/simplify/refine.hpp"
#include "host/simplify/simplify.hpp"
#include "przybylski_fixtures.hpp"

namespace dualmap {
namespace {

using namespace testing_fixtures;

/// Segmentation from the ground-truth labels (label 2.. -> 1..), planes fitted to the points.
Segmentation truth_segmentation(const Scan& s, int faces) {
  Segmentation seg;
  seg.label.assign(s.size(), 0);
  std::vector<PlaneMoments> m(faces);
  for (size_t i = 0; i < s.size(); ++i)
    if (s.valid(i) && s.label[i] >= 2) {
      seg.label[i] = s.label[i] - 1;
      m[seg.label[i] - 1].add(s.point(i).cast<double>());
    }
  for (int k = 0; k < faces; ++k) seg.planes.push_back(fit_plane(m[k], -m[k].centroid()).plane);
  return seg;
}

double triangle_area(const PlanarMesh& pm) {
  double a = 0;
  for (size_t t = 0; t < pm.triangle_count(); ++t) {
    auto v = [&](int j) {
      const uint32_t i = pm.tri[3 * t + j];
      return Eigen::Vector3d(pm.xyz[3 * i], pm.xyz[3 * i + 1], pm.xyz[3 * i + 2]);
    };
    a += 0.5 * (v(1) - v(0)).cross(v(2) - v(0)).norm();
  }
  return a;
}

const std::vector<Quad> kBox = box_room_quads();

TEST(Refine, PointsOnTheirPlanesAndBoundaryVerticesOnTheIntersectionLine) {
  const Scan s = cast_quads(60, 120, -1.2, 1.2, -0.6, 0.6, kBox, 0.005, 4);
  const Mesh mesh = grid_mesh(s, 0.3f);
  const Segmentation seg = truth_segmentation(s, 5);
  const RefineParams params;
  const std::vector<float> xyz = refine_segments(Exec{}, s, mesh, seg, params);
  size_t on_line = 0, boundary = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    const int a = seg.label[i];
    if (a == 0) continue;
    const Eigen::Vector3d p(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
    ASSERT_NEAR(seg.planes[a - 1].signed_distance(p), 0.0, 1e-5);  // smoothing: on its plane
    std::vector<int> others;
    przybylski::for_each_neighbour(mesh, i, [&](size_t j) {
      if (seg.label[j] > 0 && seg.label[j] != a) others.push_back(seg.label[j]);
    });
    if (others.empty()) continue;
    ++boundary;
    // Oracle: the smoothed point q and its distance to each line (q minus its components
    // along both normals, solved in closed form by least squares on the two planes).
    const Eigen::Vector3d x = s.point(i).cast<double>();
    const Plane& pa = seg.planes[a - 1];
    const Eigen::Vector3d q = x - pa.signed_distance(x) * pa.n;
    double nearest = INFINITY;
    for (int b : others) {
      const Plane& pb = seg.planes[b - 1];
      Eigen::Matrix<double, 2, 3> A;
      A.row(0) = pa.n.transpose();
      A.row(1) = pb.n.transpose();
      const Eigen::Vector2d r(pa.signed_distance(q), pb.signed_distance(q));
      const Eigen::Vector3d foot = q - A.transpose() * (A * A.transpose()).inverse() * r;
      nearest = std::min(nearest, (foot - q).norm());
    }
    bool on_other = false;
    for (int b : others) on_other |= std::fabs(seg.planes[b - 1].signed_distance(p)) < 1e-5;
    if (nearest <= params.sigma_p) {
      EXPECT_TRUE(on_other) << "vertex " << i << " within sigma_p of a line but not moved";
      on_line += on_other;
    } else if (!on_other) {
      EXPECT_LT((p - q).norm(), 1e-5) << "vertex " << i << " moved though no line is near";
    }
  }
  EXPECT_GT(boundary, 300u);
  EXPECT_GT(on_line, boundary / 2) << on_line << " of " << boundary;
  // The refined boundary lies on the true corner line x = 2.5, z = -1 (to the plane-fit error).
  double worst = 0;
  for (size_t i = 0; i < s.size(); ++i)
    if (seg.label[i] == 1 && std::fabs(seg.planes[3].signed_distance(
                                 Eigen::Vector3d(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]))) < 1e-5)
      worst = std::max(worst, std::hypot(xyz[3 * i] - 2.5, xyz[3 * i + 2] + 1.0));
  EXPECT_LT(worst, 0.01);
}

TEST(Refine, FarVerticesStayAndBadInputIsAnError) {
  const Scan s = cast_quads(60, 120, -1.2, 1.2, -0.6, 0.6, kBox, 0.005, 4);
  const Mesh mesh = grid_mesh(s, 0.3f);
  const Segmentation seg = truth_segmentation(s, 5);
  RefineParams tight;
  tight.sigma_p = 0.0f;  // no vertex may move to a line: smoothing only
  const std::vector<float> xyz = refine_segments(Exec{Backend::Serial, 1}, s, mesh, seg, tight);
  for (size_t i = 0; i < s.size(); ++i) {
    if (seg.label[i] == 0) continue;
    const Eigen::Vector3d p = s.point(i).cast<double>();
    const Plane& pl = seg.planes[seg.label[i] - 1];
    const Eigen::Vector3d q = p - pl.signed_distance(p) * pl.n;
    for (int k = 0; k < 3; ++k) ASSERT_NEAR(xyz[3 * i + k], q[k], 1e-5);
  }
  EXPECT_EQ(refine_segments(Exec{Backend::Tbb, 2}, s, mesh, seg, {}),
            refine_segments(Exec{Backend::Serial, 1}, s, mesh, seg, {}));
  Segmentation bad = seg;
  bad.label[0] = 9;
  EXPECT_THROW(refine_segments(Exec{}, s, mesh, bad, {}), Error);
  EXPECT_THROW(simplify_planes(mesh, bad, xyz, SimplifyMode::Squares), Error);
  EXPECT_THROW(parse_simplify_mode("cubes"), Error);
  EXPECT_EQ(parse_simplify_mode("polygon"), SimplifyMode::Polygon);
}

struct Case {
  SimplifyMode mode;
  double min_reduction;
};

class Simplify : public ::testing::TestWithParam<Case> {};

TEST_P(Simplify, BoxRoomFewerTrianglesEveryVertexWithinSigmaP) {
  const Scan s = cast_quads(120, 240, -1.3, 1.3, -0.7, 0.7, kBox, 0.005, 8);
  const Mesh mesh = grid_mesh(s, 0.3f);
  const Segmentation seg = truth_segmentation(s, 5);
  const std::vector<float> xyz = refine_segments(Exec{}, s, mesh, seg, {});
  const SimplifyParams params;
  const PlanarMesh before = simplify_planes(mesh, seg, xyz, SimplifyMode::None, params);
  const PlanarMesh after = simplify_planes(mesh, seg, xyz, GetParam().mode, params);
  ASSERT_EQ(before.triangle_count(), planar_triangle_count(mesh, seg.label));
  const double reduction = 1.0 - double(after.triangle_count()) / before.triangle_count();
  EXPECT_GE(reduction, GetParam().min_reduction)
      << before.triangle_count() << " -> " << after.triangle_count();
  // Hausdorff, refined surface -> simplified: every planar vertex within sigma_p.
  const SurfaceDistance refined = distance_to_planar_mesh(mesh, seg, xyz, after, params.sigma_p);
  EXPECT_GT(refined.points, s.size() / 2);
  EXPECT_LE(refined.max, params.sigma_p) << refined.beyond << " vertices beyond";
  // The original (noisy) points: within sigma_p plus their own distance to the plane.
  const SurfaceDistance raw = distance_to_planar_mesh(mesh, seg, s.xyz, after, 0.1);
  EXPECT_LE(raw.max, params.sigma_p + 5 * 0.005);
  // Same surface: the area changes by little (boundary simplification only).
  EXPECT_NEAR(triangle_area(after), triangle_area(before), 0.01 * triangle_area(before));
  // Triangles face the way their plane does.
  for (size_t t = 0; t < after.triangle_count(); ++t) {
    auto v = [&](int j) {
      const uint32_t i = after.tri[3 * t + j];
      return Eigen::Vector3d(after.xyz[3 * i], after.xyz[3 * i + 1], after.xyz[3 * i + 2]);
    };
    const Eigen::Vector3d nrm = (v(1) - v(0)).cross(v(2) - v(0));
    ASSERT_GE(nrm.dot(seg.planes[after.segment[t] - 1].n), 0.0);
  }
}

INSTANTIATE_TEST_SUITE_P(Modes, Simplify,
                         ::testing::Values(Case{SimplifyMode::Squares, 2.0 / 3.0},
                                           Case{SimplifyMode::Polygon, 0.99}),
                         [](const auto& info) { return simplify_mode_name(info.param.mode); });

TEST(SimplifyPolygon, WallWithAWindowKeepsTheHoleOpen) {
  // A 3 x 2 m wall at x = 3 with a 1 x 0.8 m window (four quads around it).
  const std::vector<Quad> wall{
      {{3, -1.5, -1.0}, {0, 1, 0}, {0, 0, 1}, 3.0, 0.6, 2},   // below the window
      {{3, -1.5, 0.2}, {0, 1, 0}, {0, 0, 1}, 3.0, 0.8, 2},    // above
      {{3, -1.5, -0.4}, {0, 1, 0}, {0, 0, 1}, 1.0, 0.6, 2},   // left of it
      {{3, 0.5, -0.4}, {0, 1, 0}, {0, 0, 1}, 1.0, 0.6, 2},    // right of it
  };
  const Scan s = cast_quads(100, 140, -0.5, 0.5, -0.35, 0.35, wall, 0.003, 9);
  const Mesh mesh = grid_mesh(s, 0.1f);
  const Segmentation seg = truth_segmentation(s, 1);
  const std::vector<float> xyz = refine_segments(Exec{}, s, mesh, seg, {});
  const PlanarMesh before = simplify_planes(mesh, seg, xyz, SimplifyMode::None);
  const PlanarMesh pm = simplify_planes(mesh, seg, xyz, SimplifyMode::Polygon);
  EXPECT_LE(pm.triangle_count(), 40u) << "from " << before.triangle_count();
  EXPECT_NEAR(triangle_area(pm), triangle_area(before), 0.01 * triangle_area(before));
  EXPECT_LE(distance_to_planar_mesh(mesh, seg, xyz, pm, 0.05).max, 0.05);
  // No triangle covers the middle of the window.
  Segmentation probe_seg;
  probe_seg.planes = seg.planes;
  Mesh one;
  one.rows = 2;
  one.cols = 2;
  one.tri = {kTriUpper | kTriLower, 0, 0, 0};
  probe_seg.label = {1, 1, 1, 1};
  // A 1 cm square at the window's centre (grid order (0,0) (0,1) (1,0) (1,1)): its triangles
  // have an area, so its corners are measured.
  const std::vector<float> probe{3.0f, -0.005f, -0.105f, 3.0f, 0.005f, -0.105f,
                                 3.0f, -0.005f, -0.095f, 3.0f, 0.005f, -0.095f};
  EXPECT_GT(distance_to_planar_mesh(one, probe_seg, probe, pm, 0.05).max, 0.3);
}

TEST(SimplifySquares, LargeWallLosesTwoThirdsAndKeepsItsBoundary) {
  const Scan s = cast_quads(100, 100, -0.3, 0.3, -0.3, 0.3, {kBox[0]}, 0.0, 1);
  const Mesh mesh = grid_mesh(s, 0.1f);
  const Segmentation seg = truth_segmentation(s, 1);
  const std::vector<float> xyz = refine_segments(Exec{}, s, mesh, seg, {});
  const PlanarMesh pm = simplify_planes(mesh, seg, xyz, SimplifyMode::Squares);
  const size_t before = planar_triangle_count(mesh, seg.label);
  EXPECT_EQ(before, 2u * 99 * 99);
  EXPECT_LE(pm.triangle_count(), before / 3);
  EXPECT_NEAR(triangle_area(pm), triangle_area(simplify_planes(mesh, seg, xyz, SimplifyMode::None)),
              1e-3);
  EXPECT_EQ(distance_to_planar_mesh(mesh, seg, xyz, pm, 0.01).beyond, 0u);
}

// More than 1024 rows: the row passes (squares cells, seams) split into several chunks that
// other threads run, and must give the serial mesh (their scratch is the caller's).
TEST(SimplifySquares, TallScanGivesTheSameMeshOnEveryBackEnd) {
  const Scan s = cast_quads(2100, 6, -0.02, 0.02, -0.3, 0.3, {kBox[0]}, 0.0, 1);
  const Mesh mesh = grid_mesh(s, 0.1f);
  const Segmentation seg = truth_segmentation(s, 1);
  const std::vector<float> xyz = refine_segments(Exec{}, s, mesh, seg, {});
  ASSERT_GT(planar_triangle_count(mesh, seg.label), 2u * 2000 * 5);
  for (SimplifyMode mode : {SimplifyMode::Squares, SimplifyMode::None}) {
    const PlanarMesh serial = simplify_planes(mesh, seg, xyz, mode);
    for (Exec exec : {Exec{Backend::Tbb, 2}, Exec{Backend::OpenMP, 2}, Exec{Backend::Tbb, 4}})
      for (int run = 0; run < 3; ++run) {
        const PlanarMesh pm = simplify_planes(mesh, seg, xyz, mode, {}, exec);
        EXPECT_EQ(pm.tri, serial.tri) << backend_name(exec.backend) << " x" << exec.threads;
        EXPECT_EQ(pm.xyz, serial.xyz) << backend_name(exec.backend) << " x" << exec.threads;
      }
  }
}

TEST(Simplify, EmptyAndTinyInputs) {
  Mesh none;
  Segmentation empty;
  for (SimplifyMode m : {SimplifyMode::None, SimplifyMode::Squares, SimplifyMode::Polygon})
    EXPECT_EQ(simplify_planes(none, empty, {}, m).triangle_count(), 0u);
  Scan s;
  s.resize(1, 1);
  Mesh mesh = grid_mesh(s, 0.1f);
  Segmentation seg;
  seg.label = {0};
  for (SimplifyMode m : {SimplifyMode::None, SimplifyMode::Squares, SimplifyMode::Polygon})
    EXPECT_EQ(simplify_planes(mesh, seg, s.xyz, m).triangle_count(), 0u);
}

}  // namespace
}  // namespace dualmap
