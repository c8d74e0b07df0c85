// Przybylski & Putz on the simulator's scenes with ground truth: SegComp at T = 0.8, and the
// simplification (stages 6-7) on room and office, both modes.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <memory>
#include <set>

#include "planes_ply_check.hpp"
#include "host/eval/segcomp.hpp"
#include "host/seg/przybylski/przybylski.hpp"
#include "host/sim/builtin_scenes.hpp"
#include "host/sim/ray_scene.hpp"
#include "host/sim/scanner.hpp"
#include "host/simplify/refine.hpp"
#include "host/simplify/simplify.hpp"
#include "kernels/mesh.hpp"
#include "kernels/normals.hpp"

namespace dualmap {
namespace {

/// The scene's default scan: SICK LMS 200 pattern (181 x 361), sigma = 5 mm, fixed seed.
Scan simulate(const std::string& name, uint64_t seed) {
  static auto device = std::make_shared<sim::EmbreeDevice>();
  const sim::SceneDesc desc = sim::builtin_scene(name, seed);
  const sim::RayScene scene(sim::triangulate_scene(desc), device);
  sim::ScannerConfig config;
  config.noise_sigma = 0.005;
  config.seed = seed;
  return sim::simulate_scan(scene, config,
                            sim::sensor_pose(desc.sensor.position, desc.sensor.yaw_deg));
}

struct SceneRun {
  Scan scan;
  Mesh mesh;
  Segmentation seg;
};

SceneRun segment(const std::string& name, uint64_t seed) {
  SceneRun r;
  r.scan = simulate(name, seed);
  const Exec exec{Backend::Tbb, 2};
  r.mesh = build_mesh(exec, r.scan);
  const Normals normals = estimate_normals(exec, r.scan, r.mesh);
  r.seg = segment_przybylski(exec, r.scan, r.mesh, normals);
  return r;
}

class PrzybylskiScene : public ::testing::TestWithParam<std::string> {};

TEST_P(PrzybylskiScene, CorrectDetectionAtLeastNinetyPercent) {
  const SceneRun r = segment(GetParam(), 1);
  SegCompParams sp;
  sp.tolerance = 0.8;
  sp.min_size = 50;  // ground-truth faces of fewer points are not expected to be found
  const SegCompResult res =
      segcomp(r.scan.rows, r.scan.cols, r.scan.label, r.seg.label, r.scan.xyz, sp);
  size_t gt_regions = 0;
  for (const SegCompRegion& g : res.gt) gt_regions += g.size >= sp.min_size;
  ASSERT_GT(gt_regions, 0u);
  const double rate = double(res.correct) / double(gt_regions);
  std::cout << GetParam() << ": " << segcomp_table(res) << "\n";
  EXPECT_GE(rate, 0.90) << res.correct << " of " << gt_regions;
}

INSTANTIATE_TEST_SUITE_P(Sim, PrzybylskiScene,
                         ::testing::Values("office", "polyhedra", "random"));

struct SimplifyCase {
  std::string scene;
  SimplifyMode mode;
  double min_reduction;
};

class PrzybylskiSimplify : public ::testing::TestWithParam<SimplifyCase> {};

TEST_P(PrzybylskiSimplify, FewerTrianglesAndEveryPlanarVertexWithinSigmaP) {
  const SimplifyCase& c = GetParam();
  const SceneRun r = segment(c.scene, 1);
  const RefineParams rp;
  const std::vector<float> xyz = refine_segments(Exec{}, r.scan, r.mesh, r.seg, rp);
  SimplifyParams sp;
  sp.sigma_p = rp.sigma_p;
  const size_t before = planar_triangle_count(r.mesh, r.seg.label);
  const PlanarMesh pm = simplify_planes(r.mesh, r.seg, xyz, c.mode, sp);
  const double reduction = 1.0 - double(pm.triangle_count()) / double(before);
  const SurfaceDistance d = distance_to_planar_mesh(r.mesh, r.seg, xyz, pm, sp.sigma_p);
  std::cout << c.scene << " " << simplify_mode_name(c.mode) << ": " << before << " -> "
            << pm.triangle_count() << " triangles (" << 100 * reduction
            << " % fewer), Hausdorff max " << d.max << " m mean " << d.mean << " m over "
            << d.points << " vertices (" << d.flat << " on flat triangles only)\n";
  EXPECT_GE(reduction, c.min_reduction);
  EXPECT_LE(d.max, sp.sigma_p);
  // The segments are simplified in parallel: the same mesh on every back-end.
  for (Exec exec : {Exec{Backend::Tbb, 2}, Exec{Backend::OpenMP, 2}}) {
    const PlanarMesh other = simplify_planes(r.mesh, r.seg, xyz, c.mode, sp, exec);
    EXPECT_EQ(other.xyz, pm.xyz) << backend_name(exec.backend);
    EXPECT_EQ(other.tri, pm.tri) << backend_name(exec.backend);
    EXPECT_EQ(other.segment, pm.segment) << backend_name(exec.backend);
  }
}

double faces_area(const std::vector<float>& xyz, const std::vector<uint32_t>& tri) {
  double a = 0;
  for (size_t t = 0; t + 2 < tri.size(); t += 3) {
    auto p = [&](uint32_t v) { return Eigen::Vector3d(xyz[3 * v], xyz[3 * v + 1], xyz[3 * v + 2]); };
    a += 0.5 * (p(tri[t + 1]) - p(tri[t])).cross(p(tri[t + 2]) - p(tri[t])).norm();
  }
  return a;
}

TEST(PrzybylskiSeams, OfficePlanesPlyIsValidAndTheSeamsAreClosed) {
  const SceneRun r = segment("office", 1);
  const std::vector<float> xyz = refine_segments(Exec{}, r.scan, r.mesh, r.seg);
  // Oracle: the area of every scan-mesh triangle whose three vertices lie in segments, at the
  // refined positions: the planar surface plus its seams, with no gap.
  std::vector<uint32_t> labelled;
  const size_t cols = static_cast<size_t>(r.mesh.cols);
  for (int row = 0; row + 1 < r.mesh.rows; ++row)
    for (int c = 0; c + 1 < r.mesh.cols; ++c) {
      const size_t a = static_cast<size_t>(row) * cols + c;
      for (uint8_t t : {kTriUpper, kTriLower}) {
        const size_t b = t == kTriUpper ? a + 1 : a + cols, d = a + cols + 1;
        if ((r.mesh.tri[a] & t) && r.seg.label[a] > 0 && r.seg.label[b] > 0 && r.seg.label[d] > 0)
          labelled.insert(labelled.end(), {uint32_t(a), uint32_t(b), uint32_t(d)});
      }
    }
  const double full = faces_area(xyz, labelled);
  for (SimplifyMode mode : {SimplifyMode::None, SimplifyMode::Squares, SimplifyMode::Polygon}) {
    const PlanarMesh pm = simplify_planes(r.mesh, r.seg, xyz, mode);
    EXPECT_GT(pm.seam_count(), 0u);
    expect_valid_planes_ply(pm, std::string("office_") + simplify_mode_name(mode));
    const double planar = faces_area(pm.xyz, pm.tri), seams = faces_area(pm.xyz, pm.seam_tri);
    std::cout << simplify_mode_name(mode) << ": " << pm.seam_count() << " seam triangles, area "
              << planar << " + " << seams << " m^2 of " << full << "\n";
    // Planar triangles and seams together cover the labelled surface; the flat seams left out
    // (height < 0.1 mm) hold almost no area. Polygon mode's simplified boundaries may overlap
    // or fall short of the seams by up to sigma_p, so it gets a looser bound.
    const double slack = mode == SimplifyMode::Polygon ? 0.01 : 1e-4;
    EXPECT_NEAR(planar + seams, full, slack * full) << simplify_mode_name(mode);
    SimplifyParams open;
    open.close_seams = false;
    EXPECT_EQ(simplify_planes(r.mesh, r.seg, xyz, mode, open).seam_count(), 0u);
  }
}

/// Undirected edges of `tri` as (lower, higher) vertex index pairs.
std::set<std::pair<uint32_t, uint32_t>> edges_of(const std::vector<uint32_t>& tri) {
  std::set<std::pair<uint32_t, uint32_t>> e;
  for (size_t t = 0; t + 2 < tri.size(); t += 3)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = tri[t + k], b = tri[t + (k + 1) % 3];
      e.insert({std::min(a, b), std::max(a, b)});
    }
  return e;
}

using Point3 = std::array<float, 3>;
Point3 vertex_at(const PlanarMesh& pm, uint32_t v) {
  return {pm.xyz[3 * v], pm.xyz[3 * v + 1], pm.xyz[3 * v + 2]};
}

/// The seam triangles' edges that a planar triangle shares (same two vertex indices), as
/// coordinate pairs: where the planar surface and its seams are stitched together.
std::set<std::pair<Point3, Point3>> stitched_edges(const PlanarMesh& pm) {
  const auto planar = edges_of(pm.tri);
  std::set<std::pair<Point3, Point3>> out;
  for (const auto& [a, b] : edges_of(pm.seam_tri))
    if (planar.count({a, b})) {
      const Point3 pa = vertex_at(pm, a), pb = vertex_at(pm, b);
      out.insert({std::min(pa, pb), std::max(pa, pb)});
    }
  return out;
}

std::multiset<std::array<Point3, 3>> seam_faces(const PlanarMesh& pm) {
  std::multiset<std::array<Point3, 3>> out;
  for (size_t t = 0; t + 2 < pm.seam_tri.size(); t += 3) {
    std::array<Point3, 3> f{vertex_at(pm, pm.seam_tri[t]), vertex_at(pm, pm.seam_tri[t + 1]),
                            vertex_at(pm, pm.seam_tri[t + 2])};
    std::sort(f.begin(), f.end());
    out.insert(f);
  }
  return out;
}

// Oracle: mode none keeps every grid triangle, so there each seam triangle shares its edges
// with the planar triangles beside it. The simplified modes must keep the same seams and stitch
// them to the planar triangles along the same edges, with shared vertex indices: no crack.
TEST(PrzybylskiSeams, SimplifiedModesShareTheSeamEdgesWithThePlanarTriangles) {
  for (const char* scene : {"office", "room"}) {
    const SceneRun r = segment(scene, 1);
    const std::vector<float> xyz = refine_segments(Exec{}, r.scan, r.mesh, r.seg);
    const PlanarMesh plain = simplify_planes(r.mesh, r.seg, xyz, SimplifyMode::None);
    const auto expected = stitched_edges(plain);
    ASSERT_GT(expected.size(), 100u) << scene;
    for (SimplifyMode mode : {SimplifyMode::Squares, SimplifyMode::Polygon}) {
      const PlanarMesh pm = simplify_planes(r.mesh, r.seg, xyz, mode, {}, Exec{Backend::Tbb, 2});
      EXPECT_EQ(seam_faces(pm), seam_faces(plain)) << scene << " " << simplify_mode_name(mode);
      const auto got = stitched_edges(pm);
      size_t missing = 0;
      for (const auto& e : expected) missing += !got.count(e);
      std::cout << scene << " " << simplify_mode_name(mode) << ": " << pm.seam_count()
                << " seam triangles, " << expected.size() - missing << " of " << expected.size()
                << " seam edges shared with planar triangles\n";
      EXPECT_EQ(missing, 0u) << scene << " " << simplify_mode_name(mode);
    }
  }
}

TEST(PrzybylskiSceneBackends, OfficeSegmentsAlikeOnEveryBackEnd) {
  const Scan scan = simulate("office", 1);
  std::vector<int32_t> reference;
  for (Exec exec : {Exec{Backend::Serial, 1}, Exec{Backend::Tbb, 2}, Exec{Backend::OpenMP, 2},
                    Exec{Backend::Tbb, 3}}) {
    const Mesh mesh = build_mesh(exec, scan);
    const Normals normals = estimate_normals(exec, scan, mesh);
    const Segmentation seg = segment_przybylski(exec, scan, mesh, normals);
    if (reference.empty()) reference = seg.label;
    EXPECT_EQ(seg.label, reference) << backend_name(exec.backend) << " x" << exec.threads;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Sim, PrzybylskiSimplify,
    ::testing::Values(SimplifyCase{"room", SimplifyMode::Squares, 2.0 / 3.0},
                      SimplifyCase{"room", SimplifyMode::Polygon, 0.95},
                      SimplifyCase{"office", SimplifyMode::Squares, 2.0 / 3.0},
                      SimplifyCase{"office", SimplifyMode::Polygon, 0.90}),
    [](const auto& info) {
      return info.param.scene + "_" + simplify_mode_name(info.param.mode);
    });

}  // namespace
}  // namespace dualmap
