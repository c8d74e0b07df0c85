// The overloads of stages 1-7 that write into a caller's Segmentation, refined positions and
// PlanarMesh (reusing their buffers from call to call, and the per-thread scratch kept inside)
// give exactly what fresh calls give: scan after scan, a smaller scan after a bigger one and
// back, every simplification mode, on two back-ends.
#include <gtest/gtest.h>

#include <cstring>

#include "host/core/error.hpp"
#include "host/seg/przybylski/przybylski.hpp"
#include "host/sim/builtin_scenes.hpp"
#include "host/sim/ray_scene.hpp"
#include "host/sim/scanner.hpp"
#include "host/simplify/refine.hpp"
#include "host/simplify/simplify.hpp"
#include "kernels/mesh.hpp"
#include "kernels/normals.hpp"
#include "przybylski_fixtures.hpp"

namespace dualmap {
namespace {

struct Input {
  Scan scan;
  Mesh mesh;
  Normals normals;
};

Input office() {
  const sim::SceneDesc desc = sim::builtin_scene("office", 1);
  const sim::RayScene scene(sim::triangulate_scene(desc));
  sim::ScannerConfig config;
  config.noise_sigma = 0.005;
  Input in;
  in.scan = sim::simulate_scan(scene, config,
                               sim::sensor_pose(desc.sensor.position, desc.sensor.yaw_deg));
  const Exec exec{Backend::Tbb, 2};
  in.mesh = build_mesh(exec, in.scan);
  in.normals = estimate_normals(exec, in.scan, in.mesh);
  return in;
}

/// A 90 x 180 box room (hand-made, smaller than office's 181 x 361).
Input box_room() {
  using namespace testing_fixtures;
  const std::vector<Quad> box = box_room_quads();
  Input in;
  in.scan = cast_quads(90, 180, -1.4, 1.4, -0.75, 0.75, box, 0.005, 21);
  const Exec exec{Backend::Tbb, 2};
  in.mesh = build_mesh(exec, in.scan);
  in.normals = estimate_normals(exec, in.scan, in.mesh);
  return in;
}

/// Bit for bit (the scan's NaN, no return, stays NaN in the refined positions).
bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
}

void expect_same(const Segmentation& a, const Segmentation& b, const char* what) {
  EXPECT_EQ(a.label, b.label) << what;
  ASSERT_EQ(a.planes.size(), b.planes.size()) << what;
  for (size_t k = 0; k < a.planes.size(); ++k) {
    EXPECT_EQ(a.planes[k].n, b.planes[k].n) << what;
    EXPECT_EQ(a.planes[k].d, b.planes[k].d) << what;
  }
  EXPECT_EQ(a.stage_ms.size(), b.stage_ms.size()) << what;  // the times themselves differ
}

void expect_same(const PlanarMesh& a, const PlanarMesh& b, const char* what) {
  EXPECT_TRUE(same_bits(a.xyz, b.xyz)) << what;
  EXPECT_EQ(a.tri, b.tri) << what;
  EXPECT_EQ(a.segment, b.segment) << what;
  EXPECT_EQ(a.seam_tri, b.seam_tri) << what;
}

TEST(PrzybylskiReuse, ReusedOutputsGiveTheFreshResultsWhateverCameBefore) {
  const Input big = office(), small = box_room();
  ASSERT_GT(big.scan.size(), small.scan.size());
  for (const Exec& exec : {Exec{Backend::Tbb, 2}, Exec{Backend::Serial, 1}}) {
    Segmentation seg;
    std::vector<float> xyz;
    PlanarMesh pm;
    // big, small, big: the small scan runs in buffers (and per-thread scratch) sized and
    // filled by the big one, and the big one again after the small one.
    for (const Input* in : {&big, &small, &big}) {
      const Segmentation fresh_seg = segment_przybylski(exec, in->scan, in->mesh, in->normals);
      segment_przybylski(exec, in->scan, in->mesh, in->normals, {}, seg);
      expect_same(seg, fresh_seg, "segmentation");
      const std::vector<float> fresh_xyz = refine_segments(exec, in->scan, in->mesh, fresh_seg);
      refine_segments(exec, in->scan, in->mesh, seg, {}, xyz);
      EXPECT_TRUE(same_bits(xyz, fresh_xyz));
      for (SimplifyMode mode : {SimplifyMode::Squares, SimplifyMode::Polygon, SimplifyMode::None}) {
        const PlanarMesh fresh_pm = simplify_planes(in->mesh, fresh_seg, fresh_xyz, mode, {}, exec);
        simplify_planes(in->mesh, seg, xyz, mode, {}, exec, pm);
        expect_same(pm, fresh_pm, simplify_mode_name(mode));
        EXPECT_GT(pm.triangle_count(), 0u);
      }
    }
  }
}

TEST(PrzybylskiReuse, AFailedCallLeavesTheOutputsUsable) {
  const Input small = box_room();
  const Exec exec{Backend::Tbb, 2};
  Segmentation seg;
  segment_przybylski(exec, small.scan, small.mesh, small.normals, {}, seg);
  std::vector<float> xyz;
  refine_segments(exec, small.scan, small.mesh, seg, {}, xyz);
  PlanarMesh pm;
  simplify_planes(small.mesh, seg, xyz, SimplifyMode::Squares, {}, exec, pm);
  const PlanarMesh before = pm;
  // Mismatched sizes: errors, and the outputs are as they were.
  const std::vector<float> wrong(3);
  EXPECT_THROW(simplify_planes(small.mesh, seg, wrong, SimplifyMode::Squares, {}, exec, pm),
               Error);
  expect_same(pm, before, "after a failed simplify");
  Segmentation bad = seg;
  bad.label.pop_back();
  const std::vector<float> xyz_before = xyz;
  EXPECT_THROW(refine_segments(exec, small.scan, small.mesh, bad, {}, xyz), Error);
  EXPECT_TRUE(same_bits(xyz, xyz_before));
  Normals no_normals;
  const Segmentation seg_before = seg;
  EXPECT_THROW(segment_przybylski(exec, small.scan, small.mesh, no_normals, {}, seg), Error);
  expect_same(seg, seg_before, "after a failed segmentation");
}

}  // namespace
}  // namespace dualmap
