// Kernel "mesh" on every back-end: equal to Serial (flags exactly) at 1 and 2 threads, plus
// oracles (plane fully meshed, box-corner depth jumps cut, neighbour bits vs brute force) and
// hard inputs.
#include <gtest/gtest.h>

#include <random>

#include "host/core/error.hpp"
#include "kernel_scenes.hpp"
#include "kernels/mesh.hpp"

namespace dualmap {
namespace {

using scenes::box_corner_scan;
using scenes::hard_scans;
using scenes::plane_scan;

/// Brute-force neighbour bits: walk every valid triangle, mark its three edges at both ends.
std::vector<uint8_t> brute_force_nbr(const Mesh& m) {
  std::vector<uint8_t> nbr(m.tri.size(), 0);
  auto mark = [&](int r0, int c0, int r1, int c1) {
    for (int k = 0; k < 6; ++k) {
      if (r0 + kNeighbourOffsets[k][0] == r1 && c0 + kNeighbourOffsets[k][1] == c1)
        nbr[static_cast<size_t>(r0) * m.cols + c0] |= uint8_t(1u << k);
      if (r1 + kNeighbourOffsets[k][0] == r0 && c1 + kNeighbourOffsets[k][1] == c0)
        nbr[static_cast<size_t>(r1) * m.cols + c1] |= uint8_t(1u << k);
    }
  };
  for (int r = 0; r + 1 < m.rows; ++r)
    for (int c = 0; c + 1 < m.cols; ++c) {
      const uint8_t f = m.tri[static_cast<size_t>(r) * m.cols + c];
      int v[2][3][2] = {{{r, c}, {r, c + 1}, {r + 1, c + 1}}, {{r, c}, {r + 1, c}, {r + 1, c + 1}}};
      for (int t = 0; t < 2; ++t) {
        if (!(f & (t == 0 ? kTriUpper : kTriLower))) continue;
        for (int e = 0; e < 3; ++e)
          mark(v[t][e][0], v[t][e][1], v[t][(e + 1) % 3][0], v[t][(e + 1) % 3][1]);
      }
    }
  return nbr;
}

TEST(Mesh, PlaneIsFullyMeshed) {
  const Scan s = plane_scan(30, 40, 0.01, Eigen::Vector3d(1, 0.2, -0.3).normalized(), 3.0);
  const Mesh m = build_mesh(Exec{Backend::Serial, 1}, s);
  EXPECT_EQ(m.triangle_count(), size_t(2 * 29 * 39));
  EXPECT_EQ(m.nbr, brute_force_nbr(m));
}

TEST(Mesh, BoxCornerCutsDepthJumps) {
  const Scan s = box_corner_scan(60, 80, 0.01);
  const Mesh m = build_mesh(Exec{Backend::Serial, 1}, s);
  size_t same_surface = 0, same_surface_valid = 0, across_jump_valid = 0;
  for (int r = 0; r + 1 < s.rows; ++r)
    for (int c = 0; c + 1 < s.cols; ++c) {
      const size_t i00 = size_t(r) * s.cols + c;
      const int l00 = s.label[i00], l01 = s.label[i00 + 1], l10 = s.label[i00 + s.cols],
                l11 = s.label[i00 + s.cols + 1];
      auto body = [](int l) { return l >= 10 ? 10 : l; };  // the box's faces are one body
      const int tris[2][3] = {{l00, l01, l11}, {l00, l10, l11}};
      for (int t = 0; t < 2; ++t) {
        const bool valid = m.tri[i00] & (t == 0 ? kTriUpper : kTriLower);
        const bool same = body(tris[t][0]) == body(tris[t][1]) && body(tris[t][1]) == body(tris[t][2]);
        if (same) {
          ++same_surface;
          same_surface_valid += valid;
        } else {
          across_jump_valid += valid;
        }
      }
    }
  EXPECT_EQ(across_jump_valid, 0u) << "a triangle bridges the box silhouette";
  EXPECT_GT(same_surface, 5000u);
  EXPECT_EQ(same_surface_valid, same_surface) << "a triangle on one body was cut";
  EXPECT_EQ(m.nbr, brute_force_nbr(m));
}

TEST(Mesh, GrazingTriangleIsRejected) {
  // A plane seen at 89.5 degrees incidence: every triangle is grazing.
  const double a = 89.5 * M_PI / 180.0;
  const Scan s = plane_scan(10, 10, 0.001, Eigen::Vector3d(std::cos(a), 0, std::sin(a)), 0.05);
  MeshParams p;
  p.max_edge = 100.0f;  // only the view condition can reject
  const Mesh m = build_mesh(Exec{Backend::Serial, 1}, s, p);
  EXPECT_EQ(s.valid_count(), s.size());
  EXPECT_EQ(m.triangle_count(), 0u);
  p.min_cos_view = 0.0f;
  EXPECT_GT(build_mesh(Exec{Backend::Serial, 1}, s, p).triangle_count(), 0u);
}

TEST(Mesh, BadInputThrows) {
  Scan s;
  s.resize(3, 4);
  s.xyz.pop_back();
  s.source = "bad.pcd";
  try {
    build_mesh(Exec{Backend::Serial, 1}, s);
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_EQ(e.subject(), "bad.pcd");
  }
  s.resize(3, 4);
  MeshParams p;
  p.min_cos_view = 2.0f;
  EXPECT_THROW(build_mesh(Exec{Backend::Serial, 1}, s, p), Error);
  p = MeshParams{};
  p.max_edge = std::nanf("");
  EXPECT_THROW(build_mesh(Exec{Backend::Serial, 1}, s, p), Error);
}

class MeshBackends : public ::testing::TestWithParam<Backend> {};

TEST_P(MeshBackends, EqualsSerialOnEveryScene) {
  DUALMAP_SKIP_UNAVAILABLE(GetParam());
  for (const auto& [name, scan] : hard_scans()) {
    SCOPED_TRACE(name);
    const Mesh ref = build_mesh(Exec{Backend::Serial, 1}, scan);
    ASSERT_EQ(ref.tri.size(), scan.size());
    EXPECT_EQ(ref.nbr, brute_force_nbr(ref));
    for (int threads : {1, 2}) {
      const Mesh m = build_mesh(Exec{GetParam(), threads}, scan);
      EXPECT_EQ(m.rows, scan.rows);
      EXPECT_EQ(m.cols, scan.cols);
      EXPECT_EQ(m.tri, ref.tri) << "threads " << threads;
      EXPECT_EQ(m.nbr, ref.nbr) << "threads " << threads;
    }
    if (name == "all_nan" || name == "empty_0x0" || name == "one_1x1" || name == "row_1x50" ||
        name == "col_50x1" || name == "isolated_checkerboard" || name == "duplicates") {
      EXPECT_EQ(ref.triangle_count(), 0u);
    }
  }
}

TEST_P(MeshBackends, LargeGridEqualsSerial) {
  DUALMAP_SKIP_UNAVAILABLE(GetParam());
  // Bigger than one parallel chunk, so threads really split the work.
  const Scan s = scenes::box_corner_scan(181, 361, 0.004, 0.01);
  const Mesh ref = build_mesh(Exec{Backend::Serial, 1}, s);
  for (int threads : {1, 2}) {
    const Mesh m = build_mesh(Exec{GetParam(), threads}, s);
    EXPECT_EQ(m.tri, ref.tri);
    EXPECT_EQ(m.nbr, ref.nbr);
  }
}

TEST_P(MeshBackends, EveryCornerKeepsItsOwnEdgeLimit) {
  DUALMAP_SKIP_UNAVAILABLE(GetParam());
  // Ranges drawn at random in [4, 6] m, an edge limit of 0.2 x range (0.8 .. 1.2 m) against
  // edges of 0 .. 2 m, and no view test: about half the edges pass, each decided by the
  // smaller limit of its two corners, so a back-end that pairs a corner with another's limit
  // (or point) gets other flags. 37 x 61: the rows end in every phase of 4-cell words.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> range(4.0, 6.0);
  const Scan s = scenes::cast_scan(37, 61, 0.01, 0.01,
                                   [&](const Eigen::Vector3d&, int* label) {
                                     *label = 1;
                                     return range(rng);
                                   });
  MeshParams p;
  p.max_edge = 0.0f;
  p.max_edge_rel = 0.2f;
  p.min_cos_view = 0.0f;
  const Mesh ref = build_mesh(Exec{Backend::Serial, 1}, s, p);
  const size_t triangles = 2 * static_cast<size_t>(36 * 60);
  EXPECT_GT(ref.triangle_count(), triangles / 5);
  EXPECT_LT(ref.triangle_count(), 4 * triangles / 5);
  for (int threads : {1, 2}) {
    const Mesh m = build_mesh(Exec{GetParam(), threads}, s, p);
    EXPECT_EQ(m.tri, ref.tri) << "threads " << threads;
    EXPECT_EQ(m.nbr, ref.nbr) << "threads " << threads;
  }
}

INSTANTIATE_TEST_SUITE_P(AllBackends, MeshBackends, ::testing::ValuesIn(scenes::kAllBackends),
                         scenes::backend_param_name);

}  // namespace
}  // namespace dualmap
