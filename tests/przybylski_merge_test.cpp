// Stage 5 (Przybylski & Putz §3 merging) against a plain reference: the loop of §3 with every
// cross-test mean summed in full, no caching and no bounds, on the simulator's scenes; and the
// moment bounds the fast loop decides by (cross_bounds.hpp) against the sums they bound.
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <random>

#include "host/seg/przybylski/cross_bounds.hpp"
#include "host/seg/przybylski/edges.hpp"
#include "host/seg/przybylski/stages.hpp"
#include "host/sim/builtin_scenes.hpp"
#include "host/sim/ray_scene.hpp"
#include "host/sim/scanner.hpp"
#include "kernels/mesh.hpp"
#include "kernels/normals.hpp"

namespace dualmap {
namespace {

using przybylski::mean_bounds;
using przybylski::MeanBounds;

/// Mean |distance| of the points to the plane, summed one by one as the merge loop sums.
double plain_mean(const std::vector<Eigen::Vector3d>& p, const Plane& plane) {
  double sum = 0.0;
  for (const Eigen::Vector3d& x : p) sum += std::fabs(plane.signed_distance(x));
  return p.empty() ? 0.0 : sum / static_cast<double>(p.size());
}

/// Stage 5 as §3 states it, every mean summed in full each time it is needed (the reference
/// for merge_segments, which sums lazily and decides from moment bounds where they suffice).
void reference_merge(const Scan& scan, const Mesh& mesh, std::vector<int32_t>& label,
                     std::vector<Plane>& planes, const PrzybylskiParams& params) {
  const int count = static_cast<int>(planes.size());
  if (count < 2) return;
  std::vector<std::vector<int>> adj = przybylski::segment_adjacency(mesh, label, count);
  std::vector<std::vector<Eigen::Vector3d>> points(count + 1);
  std::vector<PlaneMoments> moments(count + 1);
  for (size_t i = 0; i < label.size(); ++i)
    if (label[i] > 0 && label[i] <= count) {
      points[label[i]].push_back(scan.point(i).cast<double>());
      moments[label[i]].add(points[label[i]].back());
    }
  auto insert = [](std::vector<int>& l, int v) {
    auto it = std::lower_bound(l.begin(), l.end(), v);
    if (it == l.end() || *it != v) l.insert(it, v);
  };
  auto erase = [](std::vector<int>& l, int v) {
    auto it = std::lower_bound(l.begin(), l.end(), v);
    if (it != l.end() && *it == v) l.erase(it);
  };
  std::vector<int> into(count + 1);
  for (int k = 0; k <= count; ++k) into[k] = k;
  auto absorb = [&](int absorber, int absorbed) {
    points[absorber].insert(points[absorber].end(), points[absorbed].begin(),
                            points[absorbed].end());
    points[absorbed].clear();
    moments[absorber].merge(moments[absorbed]);
    moments[absorbed] = PlaneMoments{};
    for (int x : adj[absorbed]) {
      if (x == absorber) continue;
      insert(adj[absorber], x);
      erase(adj[x], absorbed);
      insert(adj[x], absorber);
    }
    erase(adj[absorber], absorbed);
    adj[absorbed].clear();
    into[absorbed] = absorber;
  };
  const double cap = params.merge_max_distance;
  for (bool changed = true; changed;) {
    changed = false;
    for (int s = 1; s <= count; ++s)
      for (size_t j = 0; into[s] == s && j < adj[s].size(); ++j) {
        const int t = adj[s][j];
        if (planes[s - 1].n.dot(planes[t - 1].n) <= params.merge_normal_dot) continue;
        const double st = plain_mean(points[s], planes[t - 1]);
        const double ts = plain_mean(points[t], planes[s - 1]);
        if (st > cap && ts > cap) continue;
        PlaneMoments both = moments[s];
        both.merge(moments[t]);
        if (const PlaneFit f = fit_plane(both); f.ok && f.rms > params.grow_distance) continue;
        if (st > cap || (!(ts > cap) && st > ts)) {
          absorb(t, s);
        } else {
          absorb(s, t);
          j = static_cast<size_t>(-1);
        }
        changed = true;
      }
  }
  for (auto& l : label)
    if (l > 0 && l <= count)
      while (into[l] != l) l = into[l];
  przybylski::compact_labels(label, planes);
}

Scan simulate(const std::string& name) {
  const sim::SceneDesc desc = sim::builtin_scene(name, 1);
  const sim::RayScene scene(sim::triangulate_scene(desc));
  sim::ScannerConfig config;
  config.noise_sigma = 0.005;
  return sim::simulate_scan(scene, config,
                            sim::sensor_pose(desc.sensor.position, desc.sensor.yaw_deg));
}

class PrzybylskiMergeScene : public ::testing::TestWithParam<std::string> {};

TEST_P(PrzybylskiMergeScene, SameLabelsAndPlanesAsThePlainLoopOnEveryBackEnd) {
  const Scan scan = simulate(GetParam());
  const Exec tbb{Backend::Tbb, 2};
  const Mesh mesh = build_mesh(tbb, scan);
  const Normals normals = estimate_normals(tbb, scan, mesh);
  const PrzybylskiParams params;
  // Stages 1-4, then stage 5 both ways from the same input.
  const przybylski::EdgeMasks masks = przybylski::edge_masks(tbb, scan, mesh, normals, params);
  int count = 0;
  std::vector<int32_t> label =
      przybylski::primary_segmentation(tbb, scan, mesh, normals, masks, params, count);
  const auto fits = przybylski::fit_segments(tbb, scan, label, count, params);
  std::vector<Plane> planes = przybylski::accept_segments(label, fits, params);
  przybylski::secondary_segmentation(tbb, scan, mesh, masks, label, planes, params);
  ASSERT_GE(planes.size(), 5u);
  std::vector<int32_t> want_label = label;
  std::vector<Plane> want_planes = planes;
  reference_merge(scan, mesh, want_label, want_planes, params);
  ASSERT_LT(want_planes.size(), planes.size());  // the scene has something to merge
  for (const Exec& exec : {Exec{Backend::Serial, 1}, tbb, Exec{Backend::OpenMP, 2},
                           Exec{Backend::Tbb, 3}}) {
    std::vector<int32_t> got_label = label;
    std::vector<Plane> got_planes = planes;
    przybylski::merge_segments(exec, scan, mesh, got_label, got_planes, params);
    EXPECT_EQ(got_label, want_label) << backend_name(exec.backend) << " x" << exec.threads;
    ASSERT_EQ(got_planes.size(), want_planes.size());
    for (size_t k = 0; k < got_planes.size(); ++k) {
      EXPECT_EQ(got_planes[k].n, want_planes[k].n);
      EXPECT_EQ(got_planes[k].d, want_planes[k].d);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Scenes, PrzybylskiMergeScene,
                         ::testing::Values("office", "polyhedra", "random"));

TEST(PrzybylskiCrossBounds, HoldTheSummedMeanAndAreTightWhereTheyDecide) {
  std::mt19937 rng(7);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  int settled_above = 0, settled_below = 0;
  for (int trial = 0; trial < 400; ++trial) {
    // A patch of a plane (noise sigma, offset from the reference plane, a slight tilt) far from
    // the origin on some trials (1 km: the moments' cancellation is then at its worst).
    const double far = trial % 4 == 0 ? 1000.0 : 3.0;
    const double sigma = trial % 3 == 0 ? 1e-6 : 0.005;
    const double offset = 0.02 * uni(rng), tilt = 0.01 * uni(rng);
    Plane plane;
    plane.n = Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)).normalized();
    const Eigen::Vector3d e1 = plane.n.unitOrthogonal(), e2 = plane.n.cross(e1);
    const Eigen::Vector3d centre = far * Eigen::Vector3d(uni(rng), uni(rng), uni(rng));
    plane.d = plane.n.dot(centre);
    const int n = 1 + static_cast<int>(rng() % 3000);
    std::vector<Eigen::Vector3d> p;
    PlaneMoments m;
    double extent = 0.0;
    for (int i = 0; i < n; ++i) {
      const double a = uni(rng), b = uni(rng);
      const Eigen::Vector3d x =
          centre + a * e1 + b * e2 + (offset + tilt * a + sigma * gauss(rng)) * plane.n;
      p.push_back(x.cast<float>().cast<double>());  // scan points are floats
      m.add(p.back());
      extent = std::max(extent, p.back().cwiseAbs().maxCoeff());
    }
    const double mean = plain_mean(p, plane);
    const MeanBounds b = mean_bounds(m, plane, extent);
    ASSERT_LE(b.lo, mean) << "trial " << trial;
    ASSERT_GE(b.hi, mean) << "trial " << trial;
    // Tight enough to decide: a patch well off the plane has lo near its mean; the upper
    // bound stays within the RMS (~1.25 x the mean of Gaussian noise) plus rounding.
    if (far < 10.0 && std::fabs(offset) > 5 * (sigma + std::fabs(tilt))) {
      EXPECT_GT(b.lo, 0.5 * mean) << "trial " << trial;
      ++settled_above;
    }
    if (far < 10.0 && sigma > 1e-3) {
      EXPECT_LT(b.hi, 2.0 * mean + 1e-9) << "trial " << trial;
      ++settled_below;
    }
  }
  EXPECT_GT(settled_above, 10);
  EXPECT_GT(settled_below, 10);
  // No points: nothing is settled (the caller sums).
  const MeanBounds none = mean_bounds(PlaneMoments{}, Plane{}, 0.0);
  EXPECT_FALSE(none.lo > 0.0 || none.hi <= 1e9);
}

}  // namespace
}  // namespace dualmap
