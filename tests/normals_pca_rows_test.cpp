// The CPU row loop of the PCA normals (kernels/normals_pca_rows.cpp: window moments in 16 or 4
// lanes; the reach words of windows that are not fully connected 8 at a time in AVX-512 lanes
// for windows up to 7, else one by one) against the per-element reference gpu::normal_at, bit
// for bit, on the hard scans, a large noisy box and meshes with random (also one-way) edges, for
// every window and back-end, with the AVX-512 paths (where the CPU has them) and without.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "kernel_scenes.hpp"
#include "normals_reference.hpp"
#include "kernels/mesh.hpp"
#include "kernels/normals.hpp"
#include "kernels/normals_element.hpp"
#include "kernels/normals_rows_simd.hpp"

namespace dualmap {
namespace {

const Exec kExecs[] = {{Backend::Serial, 1}, {Backend::Tbb, 2}, {Backend::OpenMP, 2}};

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), 4 * a.size()) == 0);
}

Normals reference(const Scan& scan, const Mesh& mesh, const NormalParams& np) {
  return element_reference_normals(scan, mesh, np);
}

/// The mesh with each edge bit dropped with probability `drop` (edges stay inside the grid;
/// a dropped bit leaves the reverse edge in place: one-way edges, which pca_window_reach
/// follows in one direction only).
Mesh thinned(const Mesh& m, double drop, uint32_t seed) {
  Mesh out = m;
  std::mt19937 rng(seed);
  std::bernoulli_distribution d(drop);
  for (uint8_t& b : out.nbr)
    for (int k = 0; k < 6; ++k)
      if ((b >> k & 1) && d(rng)) b = uint8_t(b & ~(1u << k));
  return out;
}

/// Every back-end, on the 16-lane AVX-512 loop (where the CPU has it) and on the 4-lane loop.
void expect_matches(const Scan& scan, const Mesh& mesh, const NormalParams& np) {
  const Normals ref = reference(scan, mesh, np);
  for (bool portable : {false, true}) {
    detail::force_portable_normal_rows(portable);
    for (const Exec& e : kExecs) {
      const Normals got = estimate_normals(e, scan, mesh, np);
      EXPECT_TRUE(same_bits(got.n, ref.n))
          << backend_name(e.backend) << " window " << np.window << " portable " << portable;
      EXPECT_TRUE(same_bits(got.planarity, ref.planarity)) << backend_name(e.backend);
    }
  }
  detail::force_portable_normal_rows(false);
}

TEST(NormalsPcaRows, MatchesPerElementReference) {
  auto v = scenes::hard_scans();
  v.emplace_back("large_box", scenes::box_corner_scan(181, 361, 0.004, 0.01));
  v.emplace_back("wide_box", scenes::box_corner_scan(37, 1030, 0.002, 0.005));
  for (const auto& [name, scan] : v) {
    SCOPED_TRACE(name);
    const Mesh mesh = build_mesh(Exec{Backend::Serial, 1}, scan);
    for (int window : {3, 5, 7, 9}) {
      NormalParams np;
      np.window = window;
      expect_matches(scan, mesh, np);
    }
  }
}

TEST(NormalsPcaRows, MatchesReferenceOnThinnedMeshesAndMinPoints) {
  const Scan scan = scenes::box_corner_scan(64, 150, 0.006, 0.004);
  const Mesh mesh = build_mesh(Exec{Backend::Serial, 1}, scan);
  int fast_windows = 0;  // the lane path must be exercised: count fully connected vertices
  for (uint8_t b : mesh.nbr) fast_windows += b == 0x3f;
  EXPECT_GT(fast_windows, 5000);
  for (double drop : {0.002, 0.02, 0.2}) {
    SCOPED_TRACE(drop);
    const Mesh m = thinned(mesh, drop, 7);
    for (int window : {3, 5, 9}) {
      for (int min_points : {3, 25, 26}) {  // 26 > 5 x 5: full windows of 5 get no normal
        NormalParams np;
        np.window = window;
        np.min_points = min_points;
        expect_matches(scan, m, np);
      }
    }
  }
}

TEST(NormalsPcaRows, MatchesReferenceWhereARowOrColumnIsCutOff) {
  // Rows 30 | 31 without vertical edges (every row still one horizontal chain), and columns
  // 70 | 71 without horizontal ones, both ways or one way: the windows across them reach only
  // their own side.
  const Scan scan = scenes::box_corner_scan(64, 150, 0.006, 0.004);
  const Mesh mesh = build_mesh(Exec{Backend::Serial, 1}, scan);
  for (int variant = 0; variant < 4; ++variant) {
    SCOPED_TRACE(variant);
    Mesh m = mesh;
    for (int c = 0; c < scan.cols && variant < 2; ++c) {
      m.nbr[30 * scan.cols + c] &= uint8_t(~((1u << 2) | (1u << 1)));  // (+1, 0), (+1, +1)
      if (variant == 0) m.nbr[31 * scan.cols + c] &= uint8_t(~((1u << 5) | (1u << 4)));
    }
    for (int r = 0; r < scan.rows && variant >= 2; ++r) {
      m.nbr[r * scan.cols + 70] &= uint8_t(~((1u << 0) | (1u << 1)));  // (0, +1), (+1, +1)
      if (variant == 2) m.nbr[r * scan.cols + 71] &= uint8_t(~((1u << 3) | (1u << 4)));
    }
    for (int window : {3, 5, 7}) {
      NormalParams np;
      np.window = window;
      expect_matches(scan, m, np);
    }
  }
}

}  // namespace
}  // namespace dualmap
