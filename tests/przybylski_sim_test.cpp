// Przybylski & Putz on the simulator's scenes with ground truth: SegComp at T = 0.8, and the
// simplification (stages 6-7) on room and office, both modes.
#include <gtest/gtest.h>

#include <memory>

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
            << d.points << " vertices\n";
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
