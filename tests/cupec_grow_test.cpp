// Alg. 1's region growing (grow_segment) against the straightforward code it replaced: each
// pass a breadth-first search over std::vectors, the fits by State::fit of the member lists,
// the normal agreement by a separate loop. The fast grow_segment (one pass sums its own fit
// moments and normals) must give the same segment: labels, plane bits, size and frontier list,
// for every seed of a whole Alg. 1 run, with and without the normal test on regrowth and with
// a range-proportional tolerance. The fast code skips probes of neighbours it knows are
// decided and regrowths it proves smaller (region_growing.cpp); the runs below take both
// paths (the counters say how often), table_scene_mug's table top among them.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <numeric>
#include <random>
#include <utility>

#include "builtin_scan.hpp"
#include "host/seg/cupec/region_growing.hpp"
#include "host/io/scan_io.hpp"
#include "host/seg/cupec/state.hpp"
#include "kernels/mesh.hpp"
#include "kernels/normals.hpp"

namespace dualmap {
namespace {

using cupec::State;

/// One breadth-first pass as first written (std::vector lists, State::criterion2/3).
void reference_pass(State& s, int seed, const Plane& plane, bool normal_test,
                    std::vector<int32_t>& out, std::vector<int32_t>& frontier) {
  out.clear();
  frontier.clear();
  std::vector<int32_t> rejected;
  s.seg[seed] = State::kGrowing;
  out.push_back(seed);
  for (size_t head = 0; head < out.size(); ++head) {
    const int v = out[head];
    bool touches_other = false;
    s.for_each_neighbour(v, [&](int u, int) {
      const int32_t su = s.seg[u];
      if (su != 0) {
        touches_other |= su > 0;
        return;
      }
      if (!s.criterion2(plane, u) || (normal_test && !s.criterion3(plane, u))) {
        s.seg[u] = State::kRejected;
        rejected.push_back(u);
        return;
      }
      s.seg[u] = State::kGrowing;
      out.push_back(u);
    });
    if (touches_other) frontier.push_back(v);
  }
  for (int32_t v : out) s.seg[v] = 0;
  for (int32_t v : rejected) s.seg[v] = 0;
}

/// grow_segment as first written.
void reference_grow(State& s, int seed, int32_t id, std::vector<int32_t>& frontier) {
  Plane plane;
  plane.n = s.normal(seed).normalized();
  plane.d = plane.n.dot(s.point(seed));
  std::vector<int32_t> members, trial, trial_frontier;
  reference_pass(s, seed, plane, true, members, frontier);
  PlaneFit members_fit;
  bool fitted = false;
  for (int round = 0; round < s.params.refits && members.size() >= 3; ++round) {
    const PlaneFit f = s.fit(members);
    members_fit = f;
    fitted = true;
    if (!f.ok) break;
    reference_pass(s, seed, f.plane, s.params.regrow_normal_test, trial, trial_frontier);
    if (trial.size() < members.size()) break;
    if (s.params.regrow_normal_agreement > 0) {
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (int32_t v : trial) mean += s.normal(v);
      if (mean.norm() > 0) mean.normalize();
      if ((mean - f.plane.n).norm() > s.params.regrow_normal_agreement * s.params.sigma_n) break;
    }
    const bool grew = trial.size() > members.size();
    std::swap(members, trial);
    std::swap(frontier, trial_frontier);
    fitted = false;
    plane = f.plane;
    if (!grew) break;
  }
  if (members.size() >= 3) {
    const PlaneFit f = fitted ? members_fit : s.fit(members);
    if (f.ok) plane = f.plane;
  }
  for (int32_t v : members) s.seg[v] = id;
  s.planes[id] = plane;
  s.size[id] = static_cast<int32_t>(members.size());
}

Scan sim_scan(const char* scene) { return testutil::simulate_builtin(scene); }

/// Alg. 1 without ExpandSegment on two States, seeds in a fixed random order: the fast and
/// the reference grow_segment must agree segment by segment. Returns the segments grown;
/// `proven` gets the regrowths the fast code proved smaller and skipped.
int compare_runs(const Scan& scan, const CupecParams& p, uint64_t* proven = nullptr) {
  const Exec e{Backend::Serial, 1};
  const Mesh mesh = build_mesh(e, scan);
  const Normals normals = estimate_normals(e, scan, mesh);
  State fast, ref;
  cupec::init_state(fast, e, scan, mesh, normals, p);
  cupec::init_state(ref, e, scan, mesh, normals, p);
  std::vector<int32_t> order;
  for (size_t v = 0; v < fast.n; ++v)
    if (fast.usable[v]) order.push_back(static_cast<int32_t>(v));
  std::shuffle(order.begin(), order.end(), std::mt19937(7));
  std::vector<int32_t> fast_frontier, ref_frontier;
  int grown = 0, large = 0;
  for (int32_t seed : order) {
    if (fast.seg[seed] != 0) {
      EXPECT_NE(ref.seg[seed], 0);
      continue;
    }
    const int32_t id = static_cast<int32_t>(fast.planes.size());
    for (State* s : {&fast, &ref}) {
      s->planes.emplace_back();
      s->size.push_back(0);
    }
    cupec::grow_segment(fast, seed, id, fast_frontier);
    reference_grow(ref, seed, id, ref_frontier);
    ++grown;
    large += fast.size[id] >= 100;
    EXPECT_EQ(fast.size[id], ref.size[id]) << "segment " << id;
    EXPECT_EQ(fast.planes[id].n, ref.planes[id].n) << "segment " << id;
    EXPECT_EQ(fast.planes[id].d, ref.planes[id].d) << "segment " << id;
    EXPECT_EQ(fast_frontier, ref_frontier) << "segment " << id;
    if (::testing::Test::HasFailure()) break;
  }
  EXPECT_EQ(fast.seg, ref.seg);
  EXPECT_GT(large, 3);
  if (proven) *proven = fast.grow_counters.proven_smaller;
  return grown;
}

TEST(CupecGrow, SameSegmentsAsTheStraightforwardCode) {
  uint64_t proven_total = 0;
  for (const char* scene : {"office", "polyhedra"}) {
    CupecParams p;
    p.sigma_p = 0.015;
    uint64_t proven = 0;
    EXPECT_GT(compare_runs(sim_scan(scene), p, &proven), 20) << scene;
    proven_total += proven;
  }
  EXPECT_GT(proven_total, 0u);  // the skipped regrowths were checked too
}

TEST(CupecGrow, SameSegmentsOnTableSceneMug) {
  const std::string path =
      std::string(DUALMAP_SHARED_DATA_DIR) + "/real/table_scene_mug_stereo_textured.pcd";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "data absent: " << path;
  CupecParams p;
  p.sigma_p = 0.005;  // what the default measures on this scan (the floor)
  uint64_t proven = 0;
  EXPECT_GT(compare_runs(read_scan(path), p, &proven), 1000);
  EXPECT_GT(proven, 0u);  // the table top's second regrowth
}

TEST(CupecGrow, SameSegmentsWithNormalTestAndRangeTolerance) {
  CupecParams p;
  p.sigma_p = 0.01;
  p.sigma_p_per_m = 0.002;  // tol[v] per vertex, not tol_uniform
  p.regrow_normal_test = true;
  p.refits = 3;
  EXPECT_GT(compare_runs(sim_scan("office"), p), 20);
  CupecParams q;
  q.sigma_p = 0.015;
  q.regrow_normal_agreement = 0;  // no normal sums
  EXPECT_GT(compare_runs(sim_scan("polyhedra"), q), 20);
}

}  // namespace
}  // namespace dualmap

namespace dualmap {
namespace {

// init_state's wedge bits (branch-free inside the grid) against the per-vertex bounds tests
// they replaced, on a simulated scan and on small grids down to 1 x 1.
TEST(CupecGrow, WedgesAsTheStraightforwardLoop) {
  std::vector<Scan> scans{sim_scan("office")};
  std::mt19937 rng(3);
  for (int rows : {1, 2, 3, 4, 7})
    for (int cols : {1, 2, 3, 4, 9}) {
      Scan s;
      s.rows = rows;
      s.cols = cols;
      s.xyz.resize(3 * s.size());
      for (size_t i = 0; i < s.size(); ++i) {  // a bumpy plane: most triangles kept
        s.xyz[3 * i] = static_cast<float>(i % cols) * 0.01f;
        s.xyz[3 * i + 1] = static_cast<float>(i / cols) * 0.01f;
        s.xyz[3 * i + 2] = 1.0f + 0.001f * static_cast<float>(rng() % 5);
      }
      scans.push_back(s);
    }
  const Exec e{Backend::Tbb, 2};
  for (const Scan& scan : scans) {
    const Mesh mesh = build_mesh(e, scan);
    const Normals normals = estimate_normals(e, scan, mesh);
    CupecParams p;
    p.sigma_p = 0.01;
    State s;
    cupec::init_state(s, e, scan, mesh, normals, p);
    const int rows = scan.rows, cols = scan.cols;
    constexpr int kCell[6][2] = {{0, 0}, {0, 0}, {0, -1}, {-1, -1}, {-1, -1}, {-1, 0}};
    constexpr uint8_t kFlag[6] = {kTriUpper, kTriLower, kTriUpper, kTriLower, kTriUpper, kTriLower};
    int triangles = 0;
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        uint8_t m = 0;
        for (int k = 0; k < 6; ++k) {
          const int rr = r + kCell[k][0], cc = c + kCell[k][1];
          if (rr < 0 || cc < 0 || rr >= rows - 1 || cc >= cols - 1) continue;
          if (mesh.tri[rr * cols + cc] & kFlag[k]) m |= static_cast<uint8_t>(1u << k);
        }
        triangles += __builtin_popcount(m);
        if (c == 0) m |= State::kFirstColumn;
        if (c >= cols - 2) m |= State::kLastCellColumn;
        ASSERT_EQ(s.wedges[static_cast<size_t>(r) * cols + c], m)
            << rows << " x " << cols << " at " << r << ", " << c;
      }
    }
    if (rows == 7 && cols == 9) {
      EXPECT_GT(triangles, 100);
    }
  }
}

}  // namespace
}  // namespace dualmap
