// Przybylski & Putz on the real scans in shared/data/real (skipped when absent): the 3DTK
// tilting scan and the 513 x 633 terrestrial scan run through stages 1-7, and the planar mesh
// written as PLY reads back unchanged.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>

#include "planes_ply_check.hpp"
#include "host/io/ply.hpp"
#include "host/io/scan_io.hpp"
#include "host/seg/przybylski/przybylski.hpp"
#include "host/simplify/planes_ply.hpp"
#include "host/simplify/refine.hpp"
#include "host/simplify/simplify.hpp"

namespace dualmap {
namespace {

class PrzybylskiReal : public ::testing::TestWithParam<std::string> {};

TEST_P(PrzybylskiReal, RunsThroughAllStagesAndWritesAValidPly) {
  const std::string path = std::string(DUALMAP_SHARED_DATA_DIR) + "/real/" + GetParam();
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " is absent";
  Scan scan = read_scan(path);
  // andreashaus-scan000.pcd keeps 3DTK's centimetres (its bounding box spans ~2.7 x 2.9 x 3.6
  // hundred units around a sensor at the origin): metres for the metric thresholds.
  if (GetParam().find(".pcd") != std::string::npos)
    for (float& v : scan.xyz) v *= 0.01f;
  const Exec exec{Backend::Tbb, 2};
  const Mesh mesh = build_mesh(exec, scan);
  const Normals normals = estimate_normals(exec, scan, mesh);
  const Segmentation seg = segment_przybylski(exec, scan, mesh, normals);
  std::cout << GetParam() << ": " << scan.rows << "x" << scan.cols << ", "
            << seg.segment_count() << " segments\n";
  EXPECT_GE(seg.segment_count(), 3);
  const std::vector<float> xyz = refine_segments(exec, scan, mesh, seg);
  const size_t before = planar_triangle_count(mesh, seg.label);
  for (SimplifyMode mode : {SimplifyMode::Squares, SimplifyMode::Polygon}) {
    const auto t0 = std::chrono::steady_clock::now();
    const PlanarMesh pm = simplify_planes(mesh, seg, xyz, mode, {}, exec);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const SurfaceDistance d = distance_to_planar_mesh(mesh, seg, xyz, pm, 0.05);
    std::cout << "  " << simplify_mode_name(mode) << ": " << before << " -> "
              << pm.triangle_count() << " triangles, Hausdorff max " << d.max << " m ("
              << d.flat << " vertices on flat triangles only), " << ms
              << " ms (not a bar: printed for docs/przybylski.md)\n";
    EXPECT_LT(pm.triangle_count(), before);
    EXPECT_LE(d.max, 0.05);
    expect_valid_planes_ply(pm, GetParam() + "_" + simplify_mode_name(mode));
  }
}

INSTANTIATE_TEST_SUITE_P(Real, PrzybylskiReal,
                         ::testing::Values("3dtk-scan000.3d", "andreashaus-scan000.pcd"),
                         [](const auto& info) {
                           return info.param.substr(0, info.param.find('-'));
                         });

}  // namespace
}  // namespace dualmap
