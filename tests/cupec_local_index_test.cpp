// The local index of ExpandSegment's cut (host/seg/cupec/local_index.*) against the per-scan
// arrays it copies: on small scans with holes and depth jumps (so mesh and grid adjacency
// differ) and random roles, every local id's grid neighbours, mesh edges, role, side, cell
// bounds and region-H wedges are those computed from the scan directly, the first ids are G_i
// and its mesh neighbours in cut_component's order, and min_cut_indexed on the index gives
// the flow and moved vertices of the same max-flow on the scan arrays (cupec_min_cut_reference.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "cupec_min_cut_reference.hpp"
#include "cupec_testutil.hpp"
#include "host/seg/cupec/cut_roles.hpp"
#include "host/seg/cupec/local_index.hpp"
#include "host/seg/cupec/min_cut.hpp"
#include "host/seg/cupec/state.hpp"

namespace dualmap {
namespace {

constexpr int kDr[6] = {0, 1, 1, 0, -1, -1}, kDc[6] = {1, 1, 0, -1, -1, 0};

struct ScanSetup {
  Scan scan;
  Mesh mesh;
  Normals normals;
};

ScanSetup make_setup(int rows, int cols, uint32_t seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::vector<int> hole(static_cast<size_t>(rows * cols)), step(static_cast<size_t>(rows * cols));
  for (auto& h : hole) h = uni(gen) < 0.06;
  for (auto& j : step) j = uni(gen) < 0.08;  // a depth jump: its cells lose their triangles
  ScanSetup st;
  st.scan = testutil::make_scan(
      rows, cols,
      [&](int r, int c) {
        const int v = r * cols + c;
        if (hole[v]) return Eigen::Vector3d(NAN, NAN, NAN);
        return Eigen::Vector3d(0.02 * c, 0.02 * r, step[v] ? 2.5 : 2.0);
      },
      [](int, int) { return 2; });
  st.mesh = testutil::make_mesh(st.scan, 0.1);
  st.normals = testutil::make_normals(st.scan, st.mesh, 3);
  return st;
}

TEST(CupecLocalIndex, MatchesTheScanArraysAndMinCut) {
  const int rows = 9, cols = 11;
  int checked = 0, grid_only = 0, regions = 0, cuts = 0, moves = 0;
  for (uint32_t trial = 0; trial < 30; ++trial) {
    const ScanSetup st = make_setup(rows, cols, 100 + trial);
    CupecParams params;
    params.sigma_p = 0.01;
    cupec::State s;
    cupec::init_state(s, {Backend::Serial, 1}, st.scan, st.mesh, st.normals, params);
    std::mt19937 gen(trial);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    // Roles: segment 1 = F, 2 = F' (in G with component 0 = G_i or 1 = another G_j), 3 other.
    s.comp.clear();
    std::vector<int32_t> gi;
    for (int v = 0; v < rows * cols; ++v) {
      if (!s.usable[v]) continue;
      const double x = uni(gen);
      const int c = v % cols;
      s.seg[v] = c < 2 ? 1 : x < 0.1 ? 3 : 2;
      if (s.seg[v] == 2 && c >= 2 && c < cols - 2 && x < 0.8) {
        s.in_g.insert(v);
        s.comp.set(v, x < 0.7 ? 0 : 1);
        if (x < 0.7) gi.push_back(v);
      }
    }
    std::shuffle(gi.begin(), gi.end(), gen);  // any order: the index keeps it
    Plane sep;
    sep.n = Eigen::Vector3d(uni(gen) - 0.5, uni(gen) - 0.5, 0.1).normalized();
    sep.d = sep.n.dot(Eigen::Vector3d(0.02 * cols * uni(gen), 0.02 * rows * uni(gen), 2.0));
    const cupec::CutRoles roles{s, 1, 2, 0, sep};
    cupec::build_cut_index(s, 1, 2, 0, gi, sep);
    const cupec::CutIndex& x = s.cut_local;

    // Membership and order: G_i and its mesh neighbours first, then the other grid neighbours.
    std::vector<int32_t> expect;
    auto push = [&](int v) {
      if (std::find(expect.begin(), expect.end(), v) == expect.end()) expect.push_back(v);
    };
    for (int32_t g : gi) {
      push(g);
      s.for_each_neighbour(g, [&](int u, int) { push(u); });
    }
    const size_t touched = expect.size();
    for (int32_t g : gi)
      for (int k = 0; k < 6; ++k) {
        const int r = g / cols + kDr[k], c = g % cols + kDc[k];
        if (r >= 0 && r < rows && c >= 0 && c < cols) push(r * cols + c);
      }
    ASSERT_EQ(x.size(), static_cast<int32_t>(expect.size())) << "trial " << trial;
    ASSERT_EQ(x.touched_end, static_cast<int32_t>(touched)) << "trial " << trial;
    grid_only += static_cast<int>(expect.size() - touched);
    for (int32_t l = 0; l < x.size(); ++l) ASSERT_EQ(x.vertex[l], expect[l]) << "trial " << trial;
    for (size_t j = 0; j < gi.size(); ++j) EXPECT_EQ(x.vertex[x.gi[j]], gi[j]);

    auto local = [&](int v) {
      const auto it = std::find(expect.begin(), expect.end(), v);
      return it == expect.end() ? cupec::CutIndex::kNone : static_cast<int32_t>(it - expect.begin());
    };
    for (int32_t l = 0; l < x.size(); ++l) {
      const int v = x.vertex[l], r = v / cols, c = v % cols;
      for (int k = 0; k < 6; ++k) {
        const int rr = r + kDr[k], cc = c + kDc[k];
        const bool in = rr >= 0 && rr < rows && cc >= 0 && cc < cols;
        EXPECT_EQ(x.grid[l][k], in ? local(rr * cols + cc) : cupec::CutIndex::kNone)
            << "trial " << trial << " v " << v << " k " << k;
        // A mesh edge of a G_i vertex always ends in the index (of another vertex, maybe not).
        if ((s.nbr[v] >> k & 1) && (x.grid[l][k] != cupec::CutIndex::kNone || (x.code[l] & 3) == cupec::kGi)) {
          ASSERT_NE(x.grid[l][k], cupec::CutIndex::kNone);
          EXPECT_EQ(x.vertex[x.grid[l][k]], v + s.delta[k]);
        }
      }
      EXPECT_EQ(x.mesh[l], s.nbr[v]);
      EXPECT_EQ(x.code[l], roles.role(v) | (roles.side(v) ? 4 : 0)) << "v " << v;
      EXPECT_EQ((x.bounds[l] & cupec::CutIndex::kFirstRow) != 0, r == 0);
      EXPECT_EQ((x.bounds[l] & cupec::CutIndex::kFirstColumn) != 0, c == 0);
      EXPECT_EQ((x.bounds[l] & cupec::CutIndex::kLastCellRow) != 0, r >= rows - 2);
      EXPECT_EQ((x.bounds[l] & cupec::CutIndex::kLastCellColumn) != 0, c >= cols - 2);
      // Region H: wedge k of v is a mesh triangle, no corner kOther, one corner in G_i. The
      // corners of wedge k at (r, c): v and its grid neighbours k and k+1.
      for (int k = 0; k < 6; ++k) {
        bool in_h = s.wedges[v] >> k & 1;
        if (in_h) {
          const int k1 = (k + 1) % 6;
          const int corner[3] = {v, (r + kDr[k]) * cols + c + kDc[k], (r + kDr[k1]) * cols + c + kDc[k1]};
          bool has_gi = false;
          for (int q : corner) {
            const cupec::CutRole role = roles.role(q);
            in_h &= role != cupec::kOther;
            has_gi |= role == cupec::kGi;
          }
          in_h &= has_gi;
        }
        EXPECT_EQ((x.region[l] >> k & 1) != 0, in_h) << "trial " << trial << " v " << v << " k " << k;
        regions += in_h;
      }
    }

    // min_cut_indexed against the scan-array max-flow on the same roles.
    const std::vector<int32_t> seg_before = s.seg;
    std::vector<int32_t> moved_local, moved_scan;
    const int flow_local = cupec::min_cut_indexed(s, 1, moved_local);
    const std::vector<int32_t> seg_local = s.seg;
    cupec::release_cut_index(s);
    for (int v = 0; v < rows * cols; ++v) ASSERT_EQ(x.local_of[v], cupec::CutIndex::kNone);
    s.seg = seg_before;
    const int flow_scan = testutil::min_cut_reference(s, 1, 2, 0, gi, sep, moved_scan);
    EXPECT_EQ(flow_local, flow_scan) << "trial " << trial;
    EXPECT_EQ(moved_local, moved_scan) << "trial " << trial;
    EXPECT_EQ(seg_local, s.seg) << "trial " << trial;
    cuts += flow_scan > 0;
    moves += !moved_scan.empty();
    ++checked;
  }
  EXPECT_EQ(checked, 30);
  // The scenes exercise what the index is for: grid-only neighbours, H, non-trivial cuts.
  EXPECT_GT(grid_only, 30);
  EXPECT_GT(regions, 100);
  EXPECT_GE(cuts, 10);
  EXPECT_GE(moves, 10);
}

}  // namespace
}  // namespace dualmap
