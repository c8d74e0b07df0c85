// The CPU row loops of kernels "mesh" and "normals" (kernels/mesh_rows.cpp) against the
// per-element reference functions they rearrange (bit for bit), the fused
// build_mesh_and_normals against the two separate calls, and the squared-length mesh tests
// against a double-precision evaluation of the conditions as written in P&P §3.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>

#include "kernel_scenes.hpp"
#include "normals_reference.hpp"
#include "kernels/mesh.hpp"
#include "kernels/mesh_element.hpp"
#include "kernels/normals.hpp"
#include "kernels/normals_element.hpp"
#include "kernels/normals_rows_simd.hpp"

namespace dualmap {
namespace {

std::vector<std::pair<std::string, Scan>> scans() {
  auto v = scenes::hard_scans();
  v.emplace_back("large_box", scenes::box_corner_scan(181, 361, 0.004, 0.01));
  v.emplace_back("wide_box", scenes::box_corner_scan(37, 1030, 0.002, 0.005));
  v.emplace_back("stride_bump_box", scenes::box_corner_scan(9, 1000, 0.002, 0.005));  // row_field_stride + 16
  v.emplace_back("lane_width_box", scenes::box_corner_scan(7, 64, 0.002, 0.005));  // whole 16-lane chunks
  v.emplace_back("one_past_lanes_box", scenes::box_corner_scan(5, 17, 0.002, 0.005));
  return v;
}

const Exec kExecs[] = {{Backend::Serial, 1}, {Backend::Tbb, 2}, {Backend::OpenMP, 2}};

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), 4 * a.size()) == 0);
}

TEST(MeshRows, MatchesPerElementReference) {
  for (const auto& [name, scan] : scans()) {
    SCOPED_TRACE(name);
    const gpu::MeshParamsGpu prm = mesh_params_gpu(scan, MeshParams{});
    std::vector<uint8_t> tri(scan.size()), nbr(scan.size());
    for (int r = 0; r < scan.rows; ++r)
      for (int c = 0; c < scan.cols; ++c)
        tri[size_t(r) * scan.cols + c] = uint8_t(gpu::mesh_cell_flags(scan.xyz.data(), r, c, prm));
    for (int r = 0; r < scan.rows; ++r)
      for (int c = 0; c < scan.cols; ++c)
        nbr[size_t(r) * scan.cols + c] = uint8_t(gpu::mesh_vertex_nbr(tri.data(), r, c, prm));
    for (const Exec& e : kExecs) {
      const Mesh m = build_mesh(e, scan);
      EXPECT_EQ(m.tri, tri) << backend_name(e.backend) << " " << e.threads;
      EXPECT_EQ(m.nbr, nbr) << backend_name(e.backend) << " " << e.threads;
    }
  }
}

// Both CPU row loops of estimate_normals(Triangle): the AVX-512 one
// (kernels/normals_rows_avx512.cpp, taken where the CPU has AVX-512F) and the portable one.
void expect_triangle_normals_match_reference() {
  NormalParams tp;
  tp.method = NormalMethod::Triangle;
  for (const auto& [name, scan] : scans()) {
    SCOPED_TRACE(name);
    const Mesh mesh = build_mesh(Exec{Backend::Serial, 1}, scan);
    const Normals ref = element_reference_normals(scan, mesh, tp);
    for (const Exec& e : kExecs) {
      const Normals got = estimate_normals(e, scan, mesh, tp);
      EXPECT_TRUE(same_bits(got.n, ref.n)) << backend_name(e.backend) << " " << e.threads;
      EXPECT_TRUE(same_bits(got.planarity, ref.planarity)) << backend_name(e.backend);
    }
  }
}

TEST(MeshRows, TriangleNormalsMatchPerElementReference) {
  if (!__builtin_cpu_supports("avx512f"))
    std::printf("note: no AVX-512F here, both cases test the portable row loop\n");
  expect_triangle_normals_match_reference();
}

TEST(MeshRows, PortableTriangleNormalsMatchPerElementReference) {
  detail::force_portable_normal_rows(true);
  expect_triangle_normals_match_reference();
  detail::force_portable_normal_rows(false);
}

TEST(MeshRows, FusedEqualsTwoCallsAndReusesStorage) {
  NormalParams tp;
  tp.method = NormalMethod::Triangle;
  Mesh mesh;
  Normals normals;
  for (const auto& [name, scan] : scans()) {  // one object pair across scans of every size
    SCOPED_TRACE(name);
    const Mesh m = build_mesh(Exec{Backend::Serial, 1}, scan);
    const Normals n = estimate_normals(Exec{Backend::Serial, 1}, scan, m, tp);
    for (const Exec& e : kExecs) {
      build_mesh_and_normals(e, scan, MeshParams{}, mesh, normals);
      EXPECT_EQ(mesh.rows, scan.rows);
      EXPECT_EQ(mesh.cols, scan.cols);
      EXPECT_EQ(mesh.tri, m.tri);
      EXPECT_EQ(mesh.nbr, m.nbr);
      EXPECT_TRUE(same_bits(normals.n, n.n)) << backend_name(e.backend);
      EXPECT_TRUE(same_bits(normals.planarity, n.planarity)) << backend_name(e.backend);
    }
    const MeshAndNormals fresh = build_mesh_and_normals(Exec{Backend::Tbb, 2}, scan);
    EXPECT_EQ(fresh.mesh.tri, m.tri);
    EXPECT_TRUE(same_bits(fresh.normals.n, n.n));
  }
}

/// Margin of one triangle's conditions in double precision, as P&P §3 writes them:
/// min over edges of (limit - length) / limit and (cos_view - min_cos) / min_cos; the triangle
/// is valid when all are >= 0. NaN when a vertex is invalid.
double triangle_margin(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                       const Eigen::Vector3d& c, const MeshParams& p) {
  auto lim = [&](const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
    return p.max_edge + p.max_edge_rel * std::min(u.norm(), v.norm());
  };
  double m = 1e300;
  const Eigen::Vector3d* v[3] = {&a, &b, &c};
  for (int e = 0; e < 3; ++e) {
    const Eigen::Vector3d& u = *v[e];
    const Eigen::Vector3d& w = *v[(e + 1) % 3];
    const double l = lim(u, w);
    m = std::min(m, (l - (w - u).norm()) / std::max(l, 1e-30));
  }
  const Eigen::Vector3d n = (b - a).cross(c - a);
  if (n.norm() == 0 || a.norm() == 0) return -1.0;
  const double cv = std::abs(a.normalized().dot(n.normalized()));
  return std::min(m, (cv - p.min_cos_view) / std::max<double>(p.min_cos_view, 1e-30));
}

TEST(MeshRows, FlagsMatchDoublePrecisionConditions) {
  const MeshParams p;
  size_t cells = 0, valid = 0;
  for (const auto& [name, scan] : scans()) {
    SCOPED_TRACE(name);
    if (name.rfind("offset_", 0) == 0) continue;  // float rounding of 1e6 coordinates dominates
    const Mesh m = build_mesh(Exec{Backend::Tbb, 2}, scan);
    auto pt = [&](int r, int c) {
      return scan.point(size_t(r) * scan.cols + c).cast<double>().eval();
    };
    for (int r = 0; r + 1 < scan.rows; ++r)
      for (int c = 0; c + 1 < scan.cols; ++c) {
        const size_t i = size_t(r) * scan.cols + c;
        const bool ok4[4] = {scan.valid(i), scan.valid(i + 1), scan.valid(i + scan.cols),
                             scan.valid(i + scan.cols + 1)};
        for (int t = 0; t < 2; ++t) {
          const bool third = t == 0 ? ok4[1] : ok4[2];
          double margin = -1.0;
          if (ok4[0] && ok4[3] && third)
            margin = triangle_margin(pt(r, c), t == 0 ? pt(r, c + 1) : pt(r + 1, c),
                                     pt(r + 1, c + 1), p);
          const bool got = (m.tri[i] & (t == 0 ? kTriUpper : kTriLower)) != 0;
          ++cells;
          valid += got;
          if (std::abs(margin) < 1e-5) continue;  // at a threshold: either answer is right
          EXPECT_EQ(got, margin > 0) << "cell " << r << "," << c << " tri " << t << " margin "
                                     << margin;
        }
      }
  }
  EXPECT_GT(valid, cells / 2);
}

}  // namespace
}  // namespace dualmap
