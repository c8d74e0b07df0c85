// Cupec's segmentation (host/seg/cupec) on analytic scans with hand-built meshes and normals.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "cupec_testutil.hpp"
#include "host/core/error.hpp"
#include "host/seg/cupec/cupec.hpp"

namespace dualmap {
namespace {

using testutil::make_mesh;
using testutil::make_normals;
using testutil::make_scan;

Eigen::Vector3d ray(int r, int c, int rows, int cols, double step) {
  const double az = (c - cols / 2) * step, el = (r - rows / 2) * step;
  return Eigen::Vector3d(std::sin(az) * std::cos(el), std::sin(el), std::cos(az) * std::cos(el));
}

/// A valley seen from the origin: planes z = 3 - slope * |x - x0| meeting at x = x0 (between
/// two columns), labels 2 (x < x0) and 3; angular step 0.3 degrees.
Scan valley(int rows, int cols, double sigma, double slope = 0.5, unsigned seed = 7) {
  const double step = 0.3 * M_PI / 180, x0 = 0.006;
  auto hit = [=](int r, int c) {
    const Eigen::Vector3d d = ray(r, c, rows, cols, step);
    // t d.z = 3 - slope |t d.x - x0|: solve on the side of the crease the ray meets.
    double t = (3.0 + slope * x0) / (d.z() + slope * d.x());
    if (t * d.x() < x0) t = (3.0 - slope * x0) / (d.z() - slope * d.x());
    return Eigen::Vector3d(t * d);
  };
  return make_scan(rows, cols, hit, [=](int r, int c) { return hit(r, c).x() < x0 ? 2 : 3; },
                   sigma, seed);
}

struct Result {
  Scan scan;
  Mesh mesh;
  Normals normals;
  Segmentation seg;
};

Result run(Scan scan, const CupecParams& p = {}, Exec exec = {Backend::Serial, 1}) {
  Result r{std::move(scan), {}, {}, {}};
  r.mesh = make_mesh(r.scan);
  r.normals = make_normals(r.scan, r.mesh);
  r.seg = segment_cupec(exec, r.scan, r.mesh, r.normals, p);
  return r;
}

/// Share of points, among those within `band` columns of the true boundary, whose label is not
/// the majority label of their ground-truth plane.
double boundary_error(const Result& r, int band) {
  std::map<std::pair<int, int>, int> votes;
  for (size_t i = 0; i < r.scan.size(); ++i)
    if (r.seg.label[i] > 0) ++votes[{r.scan.label[i], r.seg.label[i]}];
  std::map<int, std::pair<int, int>> best;  // gt -> (count, label)
  for (auto& [k, n] : votes)
    if (n > best[k.first].first) best[k.first] = {n, k.second};
  int near = 0, wrong = 0;
  for (int row = 0; row < r.scan.rows; ++row)
    for (int c = 0; c < r.scan.cols; ++c) {
      const size_t i = static_cast<size_t>(row) * r.scan.cols + c;
      bool edge = false;
      for (int dc = -band; dc <= band; ++dc) {
        const int cc = c + dc;
        if (cc >= 0 && cc < r.scan.cols && r.scan.label[row * r.scan.cols + cc] != r.scan.label[i])
          edge = true;
      }
      if (!edge) continue;
      ++near;
      wrong += r.seg.label[i] != best[r.scan.label[i]].second;
    }
  return near ? static_cast<double>(wrong) / near : 0.0;
}

TEST(Cupec, SinglePlaneIsOneSegment) {
  const int rows = 60, cols = 80;
  auto hit = [&](int r, int c) {
    const Eigen::Vector3d d = ray(r, c, rows, cols, 0.01);
    return Eigen::Vector3d(d * (2.0 / d.z()));
  };
  for (double sigma : {0.0, 0.005}) {
    const Result r = run(make_scan(rows, cols, hit, [](int, int) { return 2; }, sigma));
    ASSERT_EQ(r.seg.segment_count(), 1) << "sigma " << sigma;
    size_t in = 0;
    for (int32_t l : r.seg.label) in += l == 1;
    EXPECT_GE(in, r.scan.size() * 98 / 100);
    EXPECT_NEAR(std::abs(r.seg.planes[0].n.z()), 1.0, 1e-3);
    EXPECT_NEAR(r.seg.planes[0].n.z(), -1.0, 1e-3);  // oriented toward the sensor
    EXPECT_NEAR(r.seg.planes[0].d, -2.0, 2e-3);
  }
}

TEST(Cupec, ValleyTwoSegmentsAndExpandImprovesBoundary) {
  CupecParams with, without;
  without.expand = false;
  double err_with = 0, err_without = 0;
  for (unsigned seed = 1; seed <= 4; ++seed) {
    with.seed = without.seed = seed;
    const Result a = run(valley(60, 90, 0.005, 0.5, seed), with);
    const Result b = run(valley(60, 90, 0.005, 0.5, seed), without);
    // Two planes: two large segments (a small crease segment may remain).
    std::map<int32_t, size_t> sizes;
    for (int32_t l : a.seg.label) ++sizes[l];
    std::vector<size_t> big;
    for (auto& [l, n] : sizes)
      if (l > 0) big.push_back(n);
    std::sort(big.rbegin(), big.rend());
    ASSERT_GE(big.size(), 2u);
    EXPECT_GE(big[0] + big[1], a.scan.size() * 90 / 100) << "seed " << seed;
    EXPECT_LE(a.seg.segment_count(), 3) << "seed " << seed;
    err_with += boundary_error(a, 3);
    err_without += boundary_error(b, 3);
  }
  std::printf("valley boundary error: expand %.4f, region growing only %.4f\n", err_with / 4,
              err_without / 4);
  EXPECT_LE(err_with, 0.5 * err_without);
}

TEST(Cupec, CurvedOnlySceneGivesManySmallTightSegments) {
  // A sphere of radius 1 m, 3 m in front of the sensor: no plane anywhere.
  const int rows = 60, cols = 80;
  auto hit = [&](int r, int c) {
    const Eigen::Vector3d d = ray(r, c, rows, cols, 0.006);
    const Eigen::Vector3d o(0, 0, 3);
    const double b = d.dot(o), disc = b * b - (o.squaredNorm() - 1.0);
    if (disc < 0) return Eigen::Vector3d(NAN, NAN, NAN);
    return Eigen::Vector3d((b - std::sqrt(disc)) * d);
  };
  CupecParams p;
  p.sigma_p = 0.005;
  const Result r = run(make_scan(rows, cols, hit, [](int, int) { return 1; }, 0.001), p);
  EXPECT_GE(r.seg.segment_count(), 8);
  std::map<int32_t, std::vector<int32_t>> members;
  for (size_t i = 0; i < r.scan.size(); ++i)
    if (r.seg.label[i] > 0) members[r.seg.label[i]].push_back(static_cast<int32_t>(i));
  for (auto& [l, v] : members) {
    PlaneMoments m;
    const Eigen::Vector3d o = r.scan.point(v[0]).cast<double>();
    for (int32_t i : v) m.add(r.scan.point(i).cast<double>() - o);
    const PlaneFit f = fit_plane(m);
    ASSERT_TRUE(f.ok);
    EXPECT_LE(f.rms, p.sigma_p) << "segment " << l << " of " << v.size() << " points";
    EXPECT_LT(v.size(), r.scan.valid_count() / 4) << "segment " << l;
  }
}

TEST(Cupec, AllNanGivesNoSegments) {
  Scan s;
  s.resize(20, 30);
  s.label.assign(s.size(), 0);
  const Result r = run(s);
  EXPECT_EQ(r.seg.segment_count(), 0);
  EXPECT_EQ(r.seg.label.size(), s.size());
  for (int32_t l : r.seg.label) EXPECT_EQ(l, 0);
}

TEST(Cupec, OneValidPoint) {
  Scan s;
  s.resize(5, 5);
  s.xyz[3 * 12] = 0, s.xyz[3 * 12 + 1] = 0, s.xyz[3 * 12 + 2] = 2;
  Mesh m = make_mesh(s);
  Normals n = make_normals(s, m);
  n.n[3 * 12] = 0, n.n[3 * 12 + 1] = 0, n.n[3 * 12 + 2] = -1;  // even with a normal
  CupecParams p;
  p.min_size = 1;
  const Segmentation seg = segment_cupec({Backend::Serial, 1}, s, m, n, p);
  EXPECT_EQ(seg.segment_count(), 1);
  EXPECT_EQ(seg.label[12], 1);
  const Segmentation def = segment_cupec({Backend::Serial, 1}, s, m, n, {});
  EXPECT_EQ(def.segment_count(), 0);
}

TEST(Cupec, EmptyScan) {
  Scan s;
  s.resize(0, 0);
  const Segmentation seg = segment_cupec({}, s, make_mesh(s), make_normals(s, make_mesh(s)), {});
  EXPECT_EQ(seg.segment_count(), 0);
}

TEST(Cupec, RejectsMismatchedInputAndBadParameters) {
  const Scan s = valley(10, 10, 0.0);
  Mesh m = make_mesh(s);
  const Normals n = make_normals(s, m);
  CupecParams bad;
  bad.sigma_p = -1;
  EXPECT_THROW(segment_cupec({}, s, m, n, bad), Error);
  CupecParams bad_depth;
  bad_depth.expand_depth = -1;
  EXPECT_THROW(segment_cupec({}, s, m, n, bad_depth), Error);
  Mesh small = m;
  small.cols = 9;
  EXPECT_THROW(segment_cupec({}, s, small, n, {}), Error);
  Normals short_n = n;
  short_n.n.pop_back();
  EXPECT_THROW(segment_cupec({}, s, m, short_n, {}), Error);
}

TEST(Cupec, SameSeedSameLabelsOnEveryBackendAndThreadCount) {
  const Scan s = valley(50, 70, 0.005);
  const Mesh m = make_mesh(s);
  const Normals n = make_normals(s, m);
  const Segmentation ref = segment_cupec({Backend::Serial, 1}, s, m, n, {});
  for (Backend b : {Backend::Tbb, Backend::OpenMP})
    for (int t : {1, 2}) EXPECT_EQ(segment_cupec({b, t}, s, m, n, {}).label, ref.label);
  CupecParams other;
  other.seed = 99;
  const Segmentation diff = segment_cupec({Backend::Serial, 1}, s, m, n, other);
  EXPECT_EQ(diff.segment_count(), ref.segment_count());
}

}  // namespace
}  // namespace dualmap
