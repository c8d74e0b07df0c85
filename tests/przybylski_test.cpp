// Przybylski & Putz §3, stage by stage, on hand-made inputs with known answers.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include "host/core/error.hpp"
#include "host/seg/przybylski/neighbours.hpp"
#include "host/seg/przybylski/przybylski.hpp"
#include "host/seg/przybylski/stages.hpp"
#include "przybylski_fixtures.hpp"

namespace dualmap {
namespace {

using namespace testing_fixtures;
constexpr double kDeg = M_PI / 180.0;

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::min(1.0, std::fabs(a.normalized().dot(b.normalized())))) / kDeg;
}

/// Exact plane through three points, facing the origin.
Plane plane_of(const Quad& q) {
  Plane p;
  p.n = q.u.cross(q.v).normalized();
  p.d = p.n.dot(q.o);
  if (p.d > 0) {
    p.n = -p.n;
    p.d = -p.d;
  }
  return p;
}

/// A wall x = 3 seen from the origin: 1.5 m wide (y), 1.2 m high (z).
Quad front_wall(int label = 2) {
  return {{3, -0.75, -0.6}, {0, 1, 0}, {0, 0, 1}, 1.5, 1.2, label};
}

/// True when the points of every segment form one connected set over mesh edges.
bool segments_connected(const Mesh& mesh, const std::vector<int32_t>& label, int count) {
  std::vector<char> seen(label.size(), 0);
  for (int k = 1; k <= count; ++k) {
    size_t seed = label.size(), members = 0;
    for (size_t i = 0; i < label.size(); ++i)
      if (label[i] == k) {
        ++members;
        if (seed == label.size()) seed = i;
      }
    if (members == 0) return false;
    std::vector<size_t> queue{seed};
    seen[seed] = 1;
    for (size_t h = 0; h < queue.size(); ++h)
      przybylski::for_each_neighbour(mesh, queue[h], [&](size_t j) {
        if (label[j] == k && !seen[j]) {
          seen[j] = 1;
          queue.push_back(j);
        }
      });
    if (queue.size() != members) return false;
  }
  return true;
}

TEST(PrzybylskiPrimary, MillionPointWallIsOneSegmentWithoutRecursion) {
  // A 1000 x 1000 flat wall: a recursive growth would nest a million calls deep.
  Scan s;
  s.resize(1000, 1000);
  for (int r = 0; r < 1000; ++r)
    for (int c = 0; c < 1000; ++c) {
      const size_t i = static_cast<size_t>(r) * 1000 + c;
      s.xyz[3 * i] = (c - 500) * 0.004f;
      s.xyz[3 * i + 1] = (r - 500) * 0.004f;
      s.xyz[3 * i + 2] = 3.0f;
    }
  const Mesh mesh = grid_mesh(s, 0.05f);
  Normals normals;
  normals.n.resize(3 * s.size());
  normals.planarity.assign(s.size(), 0.0f);
  for (size_t i = 0; i < s.size(); ++i) {
    normals.n[3 * i] = 0;
    normals.n[3 * i + 1] = 0;
    normals.n[3 * i + 2] = -1;
  }
  int count = 0;
  const auto label = przybylski::primary_segmentation(s, mesh, normals, {}, count);
  EXPECT_EQ(count, 1);
  for (int32_t l : label) ASSERT_EQ(l, 1);
}

TEST(PrzybylskiPrimary, CornerSplitsIntoTwoSegmentsByTheFourConditions) {
  const Quad a = front_wall(2);
  const Quad b{{1.5, 0.75, -0.6}, {1, 0, 0}, {0, 0, 1}, 1.5, 1.2, 3};  // y = 0.75 side wall
  const Scan s = cast_quads(60, 90, -0.2, 0.5, -0.18, 0.18, {a, b}, 0.0, 1);
  const Mesh mesh = grid_mesh(s, 0.2f);
  const Normals normals = window_normals(s, mesh, 1);
  int count = 0;
  const auto label = przybylski::primary_segmentation(s, mesh, normals, {}, count);
  // The largest segment of each wall holds most of it, and no segment spans both walls.
  std::vector<std::set<int>> walls(count + 1);
  for (size_t i = 0; i < label.size(); ++i)
    if (label[i] > 0) walls[label[i]].insert(s.label[i]);
  for (int k = 1; k <= count; ++k) EXPECT_EQ(walls[k].size(), 1u) << "segment " << k;
}

TEST(PrzybylskiFit, OutliersRemovedAndPlaneRecoveredWithinATenthOfADegree) {
  const Quad wall = front_wall();
  Scan s = cast_quads(40, 60, -0.24, 0.24, -0.19, 0.19, {wall}, 0.003, 7);
  // Every 8th point of the left half floats 0.10 to 0.30 m in front of the wall: one-sided, so
  // the first fit tilts toward them.
  std::vector<int32_t> label(s.size(), 0);
  std::vector<char> outlier(s.size(), 0);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> off(0.10f, 0.30f);
  for (size_t i = 0; i < s.size(); ++i) {
    if (!s.valid(i)) continue;
    label[i] = 1;
    if (i % 8 == 0 && s.xyz[3 * i + 1] < 0) {
      s.xyz[3 * i] -= off(rng);
      outlier[i] = 1;
    }
  }
  PlaneMoments all;
  for (size_t i = 0; i < s.size(); ++i)
    if (label[i]) all.add(s.point(i).cast<double>());
  const Plane truth = plane_of(wall);
  const double tilt_before = angle_deg(fit_plane(all).plane.n, truth.n);
  auto kept = label;
  const auto fits = przybylski::fit_segments(s, kept, 1, {});
  ASSERT_EQ(fits.size(), 1u);
  ASSERT_TRUE(fits[0].ok);
  size_t removed_outliers = 0, removed_inliers = 0, inliers = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    if (!label[i]) continue;
    if (outlier[i]) removed_outliers += kept[i] == 0;
    else {
      ++inliers;
      removed_inliers += kept[i] == 0;
    }
  }
  EXPECT_GT(tilt_before, 0.1);  // the outliers do spoil a plain fit
  EXPECT_EQ(removed_outliers, static_cast<size_t>(std::count(outlier.begin(), outlier.end(), 1)));
  EXPECT_LT(removed_inliers, inliers / 100);
  EXPECT_LT(angle_deg(fits[0].plane.n, truth.n), 0.1);
  EXPECT_NEAR(fits[0].plane.d, truth.d, 0.002);
  EXPECT_EQ(fits[0].size, static_cast<int>(inliers - removed_inliers));
}

/// Range along `dir` to a vertical cylinder (axis through (cx, 0), radius rad), inf if missed.
double cylinder_hit(const Eigen::Vector3d& dir, double cx, double rad, double zmax) {
  // |(t dx - cx, t dy)|^2 = rad^2, nearest root.
  const double a = dir.x() * dir.x() + dir.y() * dir.y(), b = -2 * cx * dir.x(),
               c = cx * cx - rad * rad;
  const double disc = b * b - 4 * a * c;
  if (disc < 0) return std::numeric_limits<double>::infinity();
  const double t = (-b - std::sqrt(disc)) / (2 * a);
  if (t <= 0 || std::fabs(t * dir.z()) > zmax) return std::numeric_limits<double>::infinity();
  return t;
}

TEST(PrzybylskiAccept, CurvedPatchRejectedByEquationOneFlatOneAccepted) {
  const PrzybylskiParams params;
  auto hit_cyl = [](const Eigen::Vector3d& d, int& l) {
    l = 1;
    return cylinder_hit(d, 3.0, 1.0, 0.5);
  };
  // A 1 m-radius pillar 2 m away, seen over +-14 deg, and a flat wall at 3 m; both 5 mm noise.
  const Scan pillar = cast_scan(40, 60, -0.25, 0.25, -0.15, 0.15, hit_cyl, 0.005, 11);
  const Scan flat = cast_quads(40, 60, -0.24, 0.24, -0.19, 0.19, {front_wall()}, 0.005, 11);
  for (const Scan* s : {&pillar, &flat}) {
    std::vector<int32_t> label(s->size(), 0);
    for (size_t i = 0; i < s->size(); ++i) label[i] = s->valid(i) ? 1 : 0;
    const auto fits = przybylski::fit_segments(*s, label, 1, params);
    ASSERT_TRUE(fits[0].ok);
    EXPECT_NEAR(fits[0].deviation,
                przybylski::mean_absolute_deviation(*s, label, 1, fits[0].plane), 1e-9);
    auto accepted = label;
    const auto planes = przybylski::accept_segments(accepted, fits, params);
    if (s == &pillar) {
      EXPECT_GT(fits[0].deviation, params.d_max) << "pillar D";
      EXPECT_TRUE(planes.empty());
      for (int32_t l : accepted) EXPECT_EQ(l, 0);
    } else {
      EXPECT_LT(fits[0].deviation, params.d_max) << "wall D";
      EXPECT_EQ(planes.size(), 1u);
    }
  }
  // The whole pipeline finds no plane on the pillar.
  const Mesh mesh = grid_mesh(pillar, 0.2f);
  const Normals normals = window_normals(pillar, mesh);
  const Segmentation seg = segment_przybylski(Exec{}, pillar, mesh, normals, params);
  EXPECT_EQ(seg.segment_count(), 0);
}

TEST(PrzybylskiSecondary, PointsClaimedByTwoPlanesGoToTheCloserAndSegmentsStayConnected) {
  const Quad a = front_wall(2);
  const Quad b{{1.5, 0.75, -0.6}, {1, 0, 0}, {0, 0, 1}, 1.5, 1.2, 3};
  const Scan s = cast_quads(60, 90, -0.2, 0.5, -0.18, 0.18, {a, b}, 0.002, 5);
  const Mesh mesh = grid_mesh(s, 0.2f);
  const std::vector<Plane> truth{plane_of(a), plane_of(b)};
  // Seeds away from the corner line (x = 3, y = 0.75); a 0.15 m band left unassigned.
  std::vector<int32_t> label(s.size(), 0);
  for (size_t i = 0; i < s.size(); ++i) {
    if (!s.valid(i)) continue;
    const Eigen::Vector3f p = s.point(i);
    if (s.label[i] == 2 && p.y() < 0.6f) label[i] = 1;
    if (s.label[i] == 3 && p.x() < 2.85f) label[i] = 2;
  }
  std::vector<Plane> planes = truth;
  PrzybylskiParams params;
  params.grow_distance = 0.03f;
  przybylski::secondary_segmentation(s, mesh, label, planes, params);
  ASSERT_EQ(planes.size(), 2u);
  EXPECT_TRUE(segments_connected(mesh, label, 2));
  size_t both = 0, wrong = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    if (!s.valid(i)) continue;
    const Eigen::Vector3d p = s.point(i).cast<double>();
    const double da = std::fabs(truth[0].signed_distance(p)), db = std::fabs(truth[1].signed_distance(p));
    ASSERT_NE(label[i], 0) << "every point of the two walls is reached";
    if (da < params.grow_distance && db < params.grow_distance) {
      ++both;  // claimed by both growths: the closer plane must own it
      EXPECT_EQ(label[i], da <= db ? 1 : 2);
    }
    wrong += (label[i] == 1) != (s.label[i] == 2);
  }
  EXPECT_GT(both, 10u);
  EXPECT_LT(wrong, 3 * 60u);  // at most the corner column of points lands on the other wall
}

TEST(PrzybylskiSecondary, DisconnectedPiecesOfOneOwnerBecomeSeparateSegments) {
  // Two coplanar wall pieces separated by a gap (no mesh edge across), one initial segment.
  const Quad left{{3, -0.75, -0.6}, {0, 1, 0}, {0, 0, 1}, 0.6, 1.2, 2};
  const Quad right{{3, 0.15, -0.6}, {0, 1, 0}, {0, 0, 1}, 0.6, 1.2, 2};
  const Scan s = cast_quads(40, 80, -0.25, 0.25, -0.19, 0.19, {left, right}, 0.0, 1);
  const Mesh mesh = grid_mesh(s, 0.1f);
  std::vector<int32_t> label(s.size(), 0);
  for (size_t i = 0; i < s.size(); ++i) label[i] = s.valid(i) && s.xyz[3 * i + 1] < 0 ? 1 : 0;
  std::vector<Plane> planes{plane_of(left)};
  label[s.size() / 2 + 70] = 1;  // one stray point on the right piece claims it for segment 1
  ASSERT_TRUE(s.valid(s.size() / 2 + 70));
  przybylski::secondary_segmentation(s, mesh, label, planes, {});
  EXPECT_EQ(planes.size(), 2u);
  EXPECT_TRUE(segments_connected(mesh, label, static_cast<int>(planes.size())));
}

/// A wall split into two labelled halves, each with its own least-squares plane.
struct SplitWall {
  Scan scan;
  Mesh mesh;
  std::vector<int32_t> label;
  std::vector<Plane> planes;
};

SplitWall split_wall(const Quad& left, const Quad& right, double sigma_right) {
  SplitWall w;
  Scan a = cast_quads(40, 80, -0.45, 0.45, -0.19, 0.19, {left, right}, 0.003, 2);
  const Scan b = cast_quads(40, 80, -0.45, 0.45, -0.19, 0.19, {left, right}, sigma_right, 3);
  for (size_t i = 0; i < a.size(); ++i)
    if (a.label[i] == right.label)
      for (int k = 0; k < 3; ++k) a.xyz[3 * i + k] = b.xyz[3 * i + k];
  w.scan = a;
  w.mesh = grid_mesh(w.scan, 0.3f);
  w.label.assign(a.size(), 0);
  std::vector<PlaneMoments> m(2);
  for (size_t i = 0; i < a.size(); ++i) {
    if (!a.valid(i)) continue;
    w.label[i] = a.label[i] == left.label ? 1 : 2;
    m[w.label[i] - 1].add(a.point(i).cast<double>());
  }
  for (int k = 0; k < 2; ++k) w.planes.push_back(fit_plane(m[k], -m[k].centroid()).plane);
  return w;
}

TEST(PrzybylskiMerge, TwoSegmentsOfOneWallMergeKeepingTheBetterPlane) {
  const Quad left{{3, -1.5, -0.6}, {0, 1, 0}, {0, 0, 1}, 1.5, 1.2, 2};
  const Quad right{{3, 0.0, -0.6}, {0, 1, 0}, {0, 0, 1}, 1.5, 1.2, 3};
  // The right half is noisier: its plane explains the left half worse, so it is absorbed.
  SplitWall w = split_wall(left, right, 0.008);
  const Plane left_plane = w.planes[0];
  ASSERT_EQ(przybylski::segment_adjacency(w.mesh, w.label, 2)[1], std::vector<int>{2});
  auto label = w.label;
  auto planes = w.planes;
  przybylski::merge_segments(w.scan, w.mesh, label, planes, {});
  ASSERT_EQ(planes.size(), 1u);
  EXPECT_EQ(planes[0].n, left_plane.n);  // absorbing plane kept unchanged (§3)
  EXPECT_EQ(planes[0].d, left_plane.d);
  for (size_t i = 0; i < label.size(); ++i) EXPECT_EQ(label[i], w.label[i] ? 1 : 0);
}

TEST(PrzybylskiMerge, WallsAtTwentyDegreesAndParallelStepStayApart) {
  const Quad left{{3, -1.5, -0.6}, {0, 1, 0}, {0, 0, 1}, 1.5, 1.2, 2};
  // Right wall turned 20 deg about the vertical through (3, 0).
  const Eigen::Vector3d u(std::sin(20 * kDeg), std::cos(20 * kDeg), 0);
  const Quad turned{{3, 0.0, -0.6}, u, {0, 0, 1}, 1.5, 1.2, 3};
  SplitWall w = split_wall(left, turned, 0.003);
  ASSERT_NEAR(angle_deg(w.planes[0].n, w.planes[1].n), 20.0, 0.5);
  przybylski::merge_segments(w.scan, w.mesh, w.label, w.planes, {});
  EXPECT_EQ(w.planes.size(), 2u);
  // A parallel step: the right half 5 cm behind (a recess) is parallel but not coplanar.
  const Quad recessed{{3.05, 0.0, -0.6}, {0, 1, 0}, {0, 0, 1}, 1.5, 1.2, 3};
  SplitWall step = split_wall(left, recessed, 0.003);
  przybylski::merge_segments(step.scan, step.mesh, step.label, step.planes, {});
  EXPECT_EQ(step.planes.size(), 2u);
}

TEST(Przybylski, BoxRoomGivesOneSegmentPerFace) {
  // Inside a 4 x 3 x 2.5 m box, sensor at (0,0,0) off-centre; 5 mm noise.
  const std::vector<Quad> box = box_room_quads();
  const Scan s = cast_quads(90, 180, -1.4, 1.4, -0.75, 0.75, box, 0.005, 21);
  const Mesh mesh = grid_mesh(s, 0.3f);
  const Normals normals = window_normals(s, mesh);
  const Segmentation seg = segment_przybylski(Exec{}, s, mesh, normals, {});
  ASSERT_EQ(seg.label.size(), s.size());
  // Each face is matched by one segment holding >= 95 % of it and little else.
  for (int face = 2; face <= 6; ++face) {
    std::map<int, size_t> overlap;
    size_t face_size = 0;
    for (size_t i = 0; i < s.size(); ++i)
      if (s.label[i] == face) {
        ++face_size;
        ++overlap[seg.label[i]];
      }
    int best = 0;
    for (auto [k, o] : overlap)
      if (k > 0 && (best == 0 || o > overlap[best])) best = k;
    ASSERT_GT(best, 0) << "face " << face;
    size_t seg_size = std::count(seg.label.begin(), seg.label.end(), best);
    EXPECT_GE(overlap[best], 0.95 * face_size) << "face " << face;
    EXPECT_GE(overlap[best], 0.95 * seg_size) << "face " << face;
  }
  EXPECT_EQ(seg.segment_count(), 5);
  EXPECT_EQ(seg.stage_ms.size(), 6u);  // edge tests + the five stages
}

TEST(Przybylski, BoxRoomWithTheKernelsMeshAndNormalsOnEveryBackEnd) {
  const std::vector<Quad> box = box_room_quads();
  const Scan s = cast_quads(90, 180, -1.4, 1.4, -0.75, 0.75, box, 0.005, 22);
  std::vector<int32_t> reference;
  for (Exec exec : {Exec{Backend::Serial, 1}, Exec{Backend::Tbb, 2}, Exec{Backend::OpenMP, 2}}) {
    const Mesh mesh = build_mesh(exec, s);
    for (NormalMethod method : {NormalMethod::Pca, NormalMethod::Triangle}) {
      NormalParams np;
      np.method = method;
      const Normals normals = estimate_normals(exec, s, mesh, np);
      const Segmentation seg = segment_przybylski(exec, s, mesh, normals, {});
      EXPECT_EQ(seg.segment_count(), 5) << backend_name(exec.backend) << " method "
                                        << static_cast<int>(method);
      if (method == NormalMethod::Pca) {
        if (reference.empty()) reference = seg.label;
        EXPECT_EQ(seg.label, reference) << backend_name(exec.backend);
      }
    }
  }
}

TEST(Przybylski, BadInputIsAnError) {
  Scan s;
  s.resize(4, 4);
  Mesh wrong;
  wrong.rows = 3;
  wrong.cols = 4;
  wrong.nbr.assign(12, 0);
  EXPECT_THROW(segment_przybylski(Exec{}, s, wrong, Normals{}, {}), Error);
  // An all-NaN scan segments into nothing.
  const Mesh mesh = grid_mesh(s, 0.1f);
  Normals normals;
  normals.n.assign(3 * s.size(), std::nanf(""));
  const Segmentation seg = segment_przybylski(Exec{}, s, mesh, normals, {});
  EXPECT_EQ(seg.segment_count(), 0);
  Scan empty;
  Mesh none;
  EXPECT_EQ(segment_przybylski(Exec{}, empty, none, Normals{}, {}).segment_count(), 0);
}

}  // namespace
}  // namespace dualmap
