// The minimum cut of ExpandSegment (Alg. 2 line 15) against brute force: on small grids with
// random roles (F, F'' and G_i vertices) and random separation planes, the cut the scan-array
// max-flow (cupec_min_cut_reference.hpp, which CupecLocalIndex compares with the product's
// min_cut_indexed) returns has the smallest cost over every split of G_i between F and F''.
#include <gtest/gtest.h>

#include <climits>
#include <random>

#include "cupec_testutil.hpp"
#include "cupec_min_cut_reference.hpp"
#include "host/seg/cupec/state.hpp"

namespace dualmap {
namespace {

TEST(CupecMinCut, MatchesBruteForceOnSmallGrids) {
  const int rows = 4, cols = 6;
  const Scan scan = testutil::make_scan(
      rows, cols, [](int r, int c) { return Eigen::Vector3d(0.02 * c, 0.02 * r, 2.0); },
      [](int, int) { return 2; });
  const Mesh mesh = testutil::make_mesh(scan);
  const Normals normals = testutil::make_normals(scan, mesh);
  CupecParams params;
  params.sigma_p = 0.01;
  std::mt19937 gen(5);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  int checked = 0, positive = 0;
  for (int trial = 0; trial < 40; ++trial) {
    cupec::State s;
    cupec::init_state(s, {Backend::Serial, 1}, scan, mesh, normals, params);
    // Roles: column 0 is F (segment 1), the last column F'' (segment 2 outside G), the rest
    // G_i (segment 2, in G, component 0) except a few random F or F'' vertices among them.
    // s.in_g is empty after init_state (at rest)
    s.comp.clear();
    std::vector<int32_t> gi;
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) {
        const int v = r * cols + c;
        const double x = uni(gen);
        if (c == 0 || (c < cols - 1 && x > 0.85)) {
          s.seg[v] = 1;
        } else if (c == cols - 1 || x < -0.85) {
          s.seg[v] = 2;
        } else {
          s.seg[v] = 2;
          s.in_g.insert(v);
          s.comp.set(v, 0);
          gi.push_back(v);
        }
      }
    ASSERT_LE(gi.size(), 16u);
    Plane sep;
    sep.n = Eigen::Vector3d(uni(gen), uni(gen), 0.2 * uni(gen)).normalized();
    sep.d = sep.n.dot(Eigen::Vector3d(0.02 * (1 + 3 * (uni(gen) + 1)), 0.03 * (uni(gen) + 1), 2.0));
    auto side = [&](int v) { return s.distance(sep, v) >= 0.0; };
    // Cost of a split: edges with an end in G_i joining the F side to the F'' side, 1 each
    // when both ends lie on the same side of the separation plane (Alg. 2's cut cost).
    auto cost = [&](const std::vector<int>& on_f_side) {
      int total = 0;
      for (int v = 0; v < rows * cols; ++v)
        s.for_each_neighbour(v, [&](int u, int) {
          if (u < v || (!s.in_g.contains(v) && !s.in_g.contains(u))) return;
          if (on_f_side[v] != on_f_side[u]) total += side(v) == side(u) ? 1 : 0;
        });
      return total;
    };
    std::vector<int> split(rows * cols, 0);
    int best = INT_MAX;
    for (uint32_t mask = 0; mask < (1u << gi.size()); ++mask) {
      for (int v = 0; v < rows * cols; ++v) split[v] = s.seg[v] == 1;
      for (size_t j = 0; j < gi.size(); ++j) split[gi[j]] = mask >> j & 1;
      best = std::min(best, cost(split));
    }
    std::vector<int32_t> moved;
    const int flow = testutil::min_cut_reference(s, 1, 2, 0, gi, sep, moved);
    for (int v = 0; v < rows * cols; ++v) split[v] = s.seg[v] == 1 && !s.in_g.contains(v);
    for (int32_t v : moved) {
      EXPECT_TRUE(s.in_g.contains(v)) << "trial " << trial;
      split[v] = 1;
    }
    EXPECT_EQ(flow, best) << "trial " << trial;
    EXPECT_EQ(cost(split), best) << "trial " << trial;
    ++checked;
    positive += best > 0;
  }
  EXPECT_EQ(checked, 40);
  EXPECT_GE(positive, 20);  // most splits cost something: the test is not trivially 0 == 0
}

}  // namespace
}  // namespace dualmap
