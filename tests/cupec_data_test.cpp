// Cupec's segmentation with the project's kernels on the real scans in shared/data/real:
// SynPEB ground truth (SegComp), the 3DTK tilting scan's planarity share, every scan runs,
// and identical labels on every back-end. Skipped when the data is absent.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>

#include "host/core/error.hpp"
#include "host/eval/segcomp.hpp"
#include "host/io/scan_io.hpp"
#include "host/vk/available.hpp"
#include "host/seg/cupec/cupec.hpp"
#include "kernels/mesh.hpp"
#include "kernels/normals.hpp"

namespace dualmap {
namespace {

const std::string kReal = std::string(DUALMAP_SHARED_DATA_DIR) + "/real/";

#define REQUIRE_FILE(path) \
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "data absent: " << (path)

struct Pipeline {
  Mesh mesh;
  Normals normals;
  Segmentation seg;
};

Pipeline segment(const Scan& scan, const Exec& exec = {Backend::Tbb, 2}, const CupecParams& p = {}) {
  Pipeline out;
  out.mesh = build_mesh(exec, scan);
  out.normals = estimate_normals(exec, scan, out.mesh);
  out.seg = segment_cupec(exec, scan, out.mesh, out.normals, p);
  return out;
}

/// The sigma_p segment_cupec uses with default parameters.
double default_sigma_p(const Scan& scan, const Pipeline& run) {
  const CupecParams p;
  return std::clamp(p.noise_factor * estimate_noise({Backend::Serial, 1}, scan, run.mesh, run.normals),
                    p.sigma_p_min, p.sigma_p_max);
}

TEST(CupecData, SynPebTenOfTwelvePlanesWithDefaults) {
  const std::string path = kReal + "synpeb-test_100.pcd";
  REQUIRE_FILE(path);
  const Scan scan = read_scan(path, "intensity");
  const Pipeline run = segment(scan);
  SegCompParams sp;
  sp.gt_min_label = 10;  // SynPEB: labels >= 10 are planes
  const SegCompResult r = segcomp(scan.rows, scan.cols, scan.label, run.seg.label, scan.xyz, sp);
  std::printf("SynPEB: %zu planes, %d correct, %d over, %d under, angle %.3f deg, sigma_p %.4f\n",
              r.gt.size(), r.correct, r.over, r.under, r.angle_error_mean_deg,
              default_sigma_p(scan, run));
  EXPECT_EQ(r.gt.size(), 12u);
  EXPECT_GE(r.correct, 10);
}

TEST(CupecData, ThreeDtkMostPointsInTightSegments) {
  const std::string path = kReal + "3dtk-scan000.3d";
  REQUIRE_FILE(path);
  const Scan scan = read_scan(path);
  const Pipeline run = segment(scan);
  const double sigma_p = default_sigma_p(scan, run);
  std::map<int32_t, PlaneMoments> moments;
  std::map<int32_t, Eigen::Vector3d> origin;
  for (size_t i = 0; i < scan.size(); ++i) {
    const int32_t l = run.seg.label[i];
    if (l <= 0 || !scan.valid(i)) continue;
    if (!origin.count(l)) origin[l] = scan.point(i).cast<double>();
    moments[l].add(scan.point(i).cast<double>() - origin[l]);
  }
  size_t good = 0;
  for (auto& [l, m] : moments) {
    const PlaneFit f = fit_plane(m);
    if (f.ok && f.rms <= sigma_p) good += m.count;
  }
  const double share = static_cast<double>(good) / static_cast<double>(scan.valid_count());
  std::printf("3DTK: %d segments, %.1f %% of valid points in segments with RMS <= %.1f mm\n",
              run.seg.segment_count(), 100 * share, 1000 * sigma_p);
  EXPECT_GE(share, 0.70);
}

TEST(CupecData, RunsOnEveryRealScan) {
  if (!std::filesystem::exists(kReal)) GTEST_SKIP() << "data absent: " << kReal;
  int scans = 0;
  for (const auto& e : std::filesystem::directory_iterator(kReal)) {
    const std::string ext = e.path().extension().string();
    if (ext != ".pcd" && ext != ".3d") continue;
    const Scan scan = read_scan(e.path().string());
    const Pipeline run = segment(scan);
    ASSERT_EQ(run.seg.label.size(), scan.size()) << e.path();
    int32_t max_label = 0;
    for (int32_t l : run.seg.label) max_label = std::max(max_label, l);
    EXPECT_EQ(max_label, run.seg.segment_count()) << e.path();
    EXPECT_GT(run.seg.segment_count(), 0) << e.path();
    ++scans;
  }
  EXPECT_GE(scans, 4);
}

TEST(CupecData, SameLabelsOnEveryBackendAndThreadCount) {
  const std::string path = kReal + "synpeb-test_100.pcd";
  REQUIRE_FILE(path);
  const Scan scan = read_scan(path, "intensity");
  const Pipeline ref = segment(scan, {Backend::Serial, 1});
  for (Backend b : {Backend::Tbb, Backend::OpenMP, Backend::Vulkan})
    for (int threads : {1, 2}) {
      // Vulkan is skipped only when this machine has no device (ctest points VK_DRIVER_FILES
      // at lavapipe); with a device, any error fails the test.
      if (b == Backend::Vulkan && !vulkan_available())
        GTEST_SKIP() << "no Vulkan device: " << vulkan_unavailable_reason();
      const Pipeline run = segment(scan, {b, threads});
      EXPECT_EQ(run.seg.label, ref.seg.label) << backend_name(b) << " x" << threads;
    }
}

}  // namespace
}  // namespace dualmap
