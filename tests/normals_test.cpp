// Kernel "normals" on every back-end: equal to Serial at 1 and 2 threads; accuracy of both
// methods on simulated walls at sigma = 0, 5, 15 mm (printed, bounded); mesh-connected PCA does
// not bleed across depth jumps; hard inputs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "host/core/error.hpp"
#include "kernel_scenes.hpp"
#include "kernels/normals.hpp"
#include "kernels/normals_compare.hpp"
#include "kernels/normals_element.hpp"

namespace dualmap {
namespace {

using scenes::box_corner_scan;
using scenes::hard_scans;
using scenes::plane_scan;

double angle_deg(const float* n, const Eigen::Vector3d& truth) {
  const Eigen::Vector3d a(n[0], n[1], n[2]);
  return std::atan2(a.cross(truth).norm(), a.dot(truth)) * 180.0 / M_PI;
}

struct ErrorStats {
  double mean = 0, median = 0, p95 = 0, max = 0, coverage = 0;
};

/// Angle error (degrees) of the normals of valid vertices against `truth` (sensor-facing).
ErrorStats normal_errors(const Scan& s, const Normals& nm, const Eigen::Vector3d& truth) {
  std::vector<double> e;
  for (size_t i = 0; i < s.size(); ++i)
    if (s.valid(i) && std::isfinite(nm.n[3 * i])) e.push_back(angle_deg(&nm.n[3 * i], truth));
  ErrorStats st;
  if (e.empty()) return st;
  std::sort(e.begin(), e.end());
  for (double x : e) st.mean += x / e.size();
  st.median = e[e.size() / 2];
  st.p95 = e[std::min(e.size() - 1, e.size() * 95 / 100)];
  st.max = e.back();
  st.coverage = double(e.size()) / double(s.valid_count());
  return st;
}

NormalParams pca(int window) {
  NormalParams p;
  p.method = NormalMethod::Pca;
  p.window = window;
  return p;
}

NormalParams triangle() {
  NormalParams p;
  p.method = NormalMethod::Triangle;
  return p;
}

// The measurement behind the default method (docs/kernels.md has the table). A wall at 3 m,
// normal 25 degrees off the central ray, seen by a 0.5-degree grid (SICK LMS 200 at 0.5
// degrees: 2.6 cm spacing), Gaussian range noise sigma.
TEST(NormalAccuracy, SimulatedWallAtThreeNoiseLevels) {
  const Eigen::Vector3d n = Eigen::Vector3d(1, 0.35, 0.25).normalized();
  const Eigen::Vector3d truth = -n;  // facing the sensor at the origin
  struct Bound {
    double sigma, tri_median, pca5_median;
  };
  // Bounds ~1.5x the medians measured here (seed 7); see docs/kernels.md.
  const Bound bounds[] = {{0.0, 0.01, 0.01}, {0.005, 8.0, 2.1}, {0.015, 23.0, 7.2}};
  std::printf("%-8s %-10s %8s %8s %8s %8s %8s\n", "sigma_mm", "method", "mean", "median", "p95",
              "max", "cover");
  for (const Bound& b : bounds) {
    const Scan s = plane_scan(61, 91, 0.5 * M_PI / 180.0, n, 3.0, b.sigma, 7);
    const Mesh mesh = build_mesh(Exec{Backend::Serial, 1}, s);
    struct Row {
      const char* name;
      NormalParams p;
    } rows[] = {{"triangle", triangle()}, {"pca3", pca(3)}, {"pca5", pca(5)}, {"pca7", pca(7)}};
    for (const Row& row : rows) {
      const Normals nm = estimate_normals(Exec{Backend::Serial, 1}, s, mesh, row.p);
      const ErrorStats st = normal_errors(s, nm, truth);
      std::printf("%-8.0f %-10s %8.3f %8.3f %8.3f %8.3f %8.3f\n", b.sigma * 1000, row.name,
                  st.mean, st.median, st.p95, st.max, st.coverage);
      EXPECT_GT(st.coverage, 0.97) << row.name;
      if (std::string(row.name) == "triangle") {
        EXPECT_LT(st.median, b.tri_median);
      }
      if (std::string(row.name) == "pca5") {
        EXPECT_LT(st.median, b.pca5_median);
      }
    }
  }
}

TEST(Normals, ExactPlaneBothMethods) {
  const Eigen::Vector3d n = Eigen::Vector3d(1, -0.4, 0.3).normalized();
  const Scan s = plane_scan(40, 50, 0.01, n, 2.0);
  const Mesh mesh = build_mesh(Exec{Backend::Serial, 1}, s);
  for (const NormalParams& p : {triangle(), pca(3), pca(5), pca(9)}) {
    const Normals nm = estimate_normals(Exec{Backend::Serial, 1}, s, mesh, p);
    const ErrorStats st = normal_errors(s, nm, -n);
    EXPECT_EQ(st.coverage, 1.0);
    EXPECT_LT(st.max, 0.05) << "window " << p.window;  // float rounding only
    for (size_t i = 0; i < s.size(); ++i) {
      EXPECT_LT(nm.planarity[i], 1e-3f);
      const Eigen::Vector3f ni(nm.n[3 * i], nm.n[3 * i + 1], nm.n[3 * i + 2]);
      EXPECT_NEAR(ni.norm(), 1.0f, 1e-5f);
      EXPECT_GE(ni.dot(-s.point(i)), 0.0f) << "not facing the sensor";
    }
  }
}

TEST(Normals, PcaStaysOnItsSideOfDepthJumps) {
  // Every wall vertex, also right next to the box silhouette, keeps the wall normal: the PCA
  // window holds only mesh-connected vertices, never the box 2.5 m in front.
  const Scan s = box_corner_scan(60, 80, 0.01);
  const Mesh mesh = build_mesh(Exec{Backend::Serial, 1}, s);
  for (const NormalParams& p : {triangle(), pca(5), pca(9)}) {
    const Normals nm = estimate_normals(Exec{Backend::Serial, 1}, s, mesh, p);
    size_t wall = 0;
    for (size_t i = 0; i < s.size(); ++i) {
      if (s.label[i] != 1 || !std::isfinite(nm.n[3 * i])) continue;
      ++wall;
      EXPECT_LT(angle_deg(&nm.n[3 * i], {-1, 0, 0}), 0.05) << "vertex " << i;
    }
    EXPECT_GT(wall, 1000u);
  }
  // The box's corner edge is not planar: its planarity score rises above the faces'.
  const Normals nm = estimate_normals(Exec{Backend::Serial, 1}, s, mesh, pca(5));
  float edge_max = 0;
  for (size_t i = 0; i + 1 < s.size(); ++i)
    if (s.label[i] >= 10 && s.label[i + 1] >= 10 && s.label[i] != s.label[i + 1])
      edge_max = std::max(edge_max, nm.planarity[i]);
  EXPECT_GT(edge_max, 0.01f);
}

TEST(Normals, DegenerateInputsGiveNaN) {
  for (const auto& [name, s] : hard_scans()) {
    if (name != "row_1x50" && name != "col_50x1" && name != "isolated_checkerboard" &&
        name != "duplicates" && name != "all_nan" && name != "one_1x1")
      continue;
    SCOPED_TRACE(name);
    const Mesh mesh = build_mesh(Exec{Backend::Serial, 1}, s);
    for (const NormalParams& p : {triangle(), pca(5)}) {
      const Normals nm = estimate_normals(Exec{Backend::Serial, 1}, s, mesh, p);
      for (size_t i = 0; i < s.size(); ++i) {
        EXPECT_TRUE(std::isnan(nm.n[3 * i]));
        EXPECT_TRUE(std::isnan(nm.planarity[i]));
      }
    }
  }
}

// normal_from_sums (the Triangle method's last step, one division for both quotients): the
// unit normal toward the sensor, planarity 1 - |sum t| / sum |t|, and NaN where there is no sum
// or |sum t| sum |t| leaves the float range.
TEST(Normals, TriangleSumsGiveTheNormalThePlanarityOrNaN) {
  using gpu::TriangleWeight;
  using gpu::vec3;
  const vec3 origin = {0.0f, 0.0f, 0.0f};
  vec3 n;
  float pl;
  // Two coplanar shares facing the sensor at the origin from p = (0, 0, -5): n = +z, flat.
  gpu::normal_from_sums(TriangleWeight{{0.0f, 0.0f, 2.0f}, 2.0f}, vec3{0.0f, 0.0f, -5.0f}, origin,
                        n, pl);
  EXPECT_FLOAT_EQ(n.z, 1.0f);
  EXPECT_EQ(n.x, 0.0f);
  EXPECT_EQ(n.y, 0.0f);
  EXPECT_EQ(pl, 0.0f);
  // The same sum seen from the other side: flipped toward the sensor.
  gpu::normal_from_sums(TriangleWeight{{0.0f, 0.0f, 2.0f}, 2.0f}, vec3{0.0f, 0.0f, 5.0f}, origin,
                        n, pl);
  EXPECT_FLOAT_EQ(n.z, -1.0f);
  // Two unit shares 90 degrees apart: |sum t| = sqrt 2 of sum |t| = 2.
  gpu::normal_from_sums(TriangleWeight{{1.0f, 0.0f, 1.0f}, 2.0f}, vec3{-1.0f, 0.0f, -1.0f},
                        origin, n, pl);
  EXPECT_NEAR(n.x, 0.70710678f, 1e-6f);
  EXPECT_NEAR(n.z, 0.70710678f, 1e-6f);
  EXPECT_NEAR(pl, 1.0f - 0.70710678f, 1e-6f);
  // No valid triangle, a zero sum, and sums whose product |sum t| sum |t| under- or overflows.
  for (const TriangleWeight& s :
       {TriangleWeight{{0.0f, 0.0f, 0.0f}, 0.0f}, TriangleWeight{{0.0f, 0.0f, 0.0f}, 1.0f},
        TriangleWeight{{0.0f, 0.0f, 1e-20f}, 1e-20f}, TriangleWeight{{0.0f, 0.0f, 1e20f}, 1e20f}}) {
    gpu::normal_from_sums(s, vec3{0.0f, 0.0f, -5.0f}, origin, n, pl);
    EXPECT_TRUE(std::isnan(n.x) && std::isnan(n.y) && std::isnan(n.z));
    EXPECT_TRUE(std::isnan(pl));
  }
  // Just inside the range on both sides: a normal.
  for (const float a : {1e-19f, 1e19f}) {
    gpu::normal_from_sums(TriangleWeight{{0.0f, 0.0f, a}, a}, vec3{0.0f, 0.0f, -5.0f}, origin, n,
                          pl);
    EXPECT_FLOAT_EQ(n.z, 1.0f);
    EXPECT_EQ(pl, 0.0f);
  }
}

TEST(Normals, BadInputThrows) {
  const Scan s = plane_scan(5, 6, 0.01, {1, 0, 0}, 2.0);
  const Mesh mesh = build_mesh(Exec{Backend::Serial, 1}, s);
  EXPECT_THROW(estimate_normals(Exec{Backend::Serial, 1}, s, mesh, pca(4)), Error);
  EXPECT_THROW(estimate_normals(Exec{Backend::Serial, 1}, s, mesh, pca(11)), Error);
  NormalParams p = pca(5);
  p.min_points = 2;
  EXPECT_THROW(estimate_normals(Exec{Backend::Serial, 1}, s, mesh, p), Error);
  Mesh wrong = mesh;
  wrong.tri.pop_back();
  EXPECT_THROW(estimate_normals(Exec{Backend::Serial, 1}, s, wrong), Error);
}

class NormalsBackends : public ::testing::TestWithParam<Backend> {};

// Cross-back-end tolerance: the CPU back-ends run the same element function with
// -ffp-contract=off, so they agree bit for bit (measured max |diff| = 0, asserted, and no sign
// difference). The GPU back-end (different sqrt/acos/cos rounding) is allowed kGpuNormalTol per
// component (kernels/normals_compare.hpp; measured maximum in docs/kernels.md), and normals
// within grazing_bound(kGpuNormalTol) of perpendicular to the viewing ray are compared up to
// sign (their orientation follows rounding).
void expect_same(const Scan& scan, const Normals& a, const Normals& ref, Backend b) {
  const bool gpu = b == Backend::Vulkan;
  const NormalsAgreement ag = compare_normals(scan, ref, a, gpu ? kGpuNormalTol : 0.0f);
  EXPECT_EQ(ag.mismatch, "");
  if (!gpu) {
    EXPECT_EQ(ag.max_diff, 0.0f);
    EXPECT_EQ(ag.sign_free, 0u);
  }
  std::printf("  %s: max |diff| %.3g, %zu grazing normal(s) up to sign\n", backend_name(b),
              ag.max_diff, ag.sign_free);
}

// compare_normals itself: a flipped normal passes only where it is grazing, a difference above
// the tolerance and a NaN pattern difference fail.
TEST(Normals, CompareUpToSignOnlyAtGrazingVertices) {
  Scan s;
  s.resize(1, 2);
  const float xyz[6] = {1, 0, 0, 0, 2, 0};
  s.xyz.assign(xyz, xyz + 6);
  Normals ref;
  const float tol = 1e-3f;
  const float g = 0.5f * grazing_bound(tol);  // |cos_view| of vertex 0: grazing
  ref.n = {-g, std::sqrt(1 - g * g), 0.0f, 0.0f, -1.0f, 0.0f};  // vertex 1 faces the sensor
  ref.planarity = {0.1f, 0.2f};
  Normals got = ref;
  EXPECT_EQ(compare_normals(s, ref, got, 0.0f).mismatch, "");
  for (int k = 0; k < 3; ++k) got.n[k] = -got.n[k];  // flip the grazing one: allowed
  NormalsAgreement a = compare_normals(s, ref, got, tol);
  EXPECT_EQ(a.mismatch, "");
  EXPECT_EQ(a.sign_free, 1u);
  EXPECT_NE(compare_normals(s, ref, got, 0.0f).mismatch, "");  // not at tolerance 0
  got = ref;
  for (int k = 3; k < 6; ++k) got.n[k] = -got.n[k];  // flip the facing one: a mismatch
  EXPECT_NE(compare_normals(s, ref, got, tol).mismatch, "");
  got = ref;
  got.planarity[1] += 2 * tol;
  EXPECT_NE(compare_normals(s, ref, got, tol).mismatch, "");
  got = ref;
  got.n[4] += 0.5f * tol;
  a = compare_normals(s, ref, got, tol);
  EXPECT_EQ(a.mismatch, "");
  EXPECT_NEAR(a.max_diff, 0.5f * tol, 1e-7f);
  got.n[3] = std::nanf("");
  EXPECT_NE(compare_normals(s, ref, got, tol).mismatch, "");
}

TEST_P(NormalsBackends, EqualsSerialOnEveryScene) {
  DUALMAP_SKIP_UNAVAILABLE(GetParam());
  auto scans = hard_scans();
  scans.emplace_back("large_box", box_corner_scan(101, 181, 0.006, 0.01));
  for (const auto& [name, scan] : scans) {
    SCOPED_TRACE(name);
    const Mesh mesh = build_mesh(Exec{Backend::Serial, 1}, scan);
    const bool large = scan.size() > 10000;
    for (const NormalParams& p : {triangle(), pca(3), pca(5), pca(9)}) {
      if (large && (p.window == 3 || p.window == 9)) continue;  // keep the suite fast
      const Normals ref = estimate_normals(Exec{Backend::Serial, 1}, scan, mesh, p);
      for (int threads : {1, 2})
        expect_same(scan, estimate_normals(Exec{GetParam(), threads}, scan, mesh, p), ref,
                    GetParam());
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllBackends, NormalsBackends, ::testing::ValuesIn(scenes::kAllBackends),
                         scenes::backend_param_name);

}  // namespace
}  // namespace dualmap
