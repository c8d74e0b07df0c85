// The per-edge tests of Przybylski & Putz §3 (host/seg/przybylski/edges.cpp: each mesh edge
// measured once, row by row, bits handed to the far end) against a direct evaluation of the
// conditions for every vertex and each of its six neighbours, on simulated scans with invalid
// points and duplicate points (zero-length steps) mixed in.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include "host/seg/przybylski/edges.hpp"
#include "host/sim/builtin_scenes.hpp"
#include "host/sim/ray_scene.hpp"
#include "host/sim/scanner.hpp"
#include "kernels/mesh.hpp"
#include "kernels/normals.hpp"

namespace dualmap {
namespace {

Scan simulate(const std::string& name) {
  static auto device = std::make_shared<sim::EmbreeDevice>();
  const sim::SceneDesc desc = sim::builtin_scene(name, 1);
  const sim::RayScene scene(sim::triangulate_scene(desc), device);
  sim::ScannerConfig config;
  config.noise_sigma = 0.005;
  return sim::simulate_scan(scene, config,
                            sim::sensor_pose(desc.sensor.position, desc.sensor.yaw_deg));
}

/// Every 97th point lost (no return) and every 89th a copy of its right neighbour (a step of
/// length zero), so the invalid-end and duplicate-point branches of the conditions are hit.
void damage(Scan& scan) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (size_t i = 0; i + 1 < scan.size(); ++i) {
    if (i % 97 == 0)
      for (int k = 0; k < 3; ++k) scan.xyz[3 * i + k] = nan;
    else if (i % 89 == 0)
      for (int k = 0; k < 3; ++k) scan.xyz[3 * i + k] = scan.xyz[3 * (i + 1) + k];
  }
}

/// Bits k of vertex i by the §3 conditions read directly (edges.hpp): near = mesh neighbour k,
/// i valid and on the mesh, |p_j - p_i| < max_step + max_step_rel * range(i); primary = near,
/// both normals finite, |n_i . n_j| > min_normal_dot and (a zero step, or)
/// |n_i . unit(p_j - p_i)| < max_step_normal_dot.
void expected_bits(const Scan& scan, const Mesh& mesh, const Normals& normals,
                   const PrzybylskiParams& params, size_t i, unsigned& near, unsigned& primary) {
  near = primary = 0;
  const float* p = &scan.xyz[3 * i];
  if (mesh.nbr[i] == 0 || !(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2])))
    return;
  const Eigen::Vector3f o = sensor_origin(scan);
  const float range = std::sqrt((p[0] - o.x()) * (p[0] - o.x()) + (p[1] - o.y()) * (p[1] - o.y()) +
                                (p[2] - o.z()) * (p[2] - o.z()));
  const float limit = params.max_step + params.max_step_rel * range;
  const int r = static_cast<int>(i) / mesh.cols, c = static_cast<int>(i) % mesh.cols;
  const float* ni = &normals.n[3 * i];
  for (int k = 0; k < 6; ++k) {
    const int rr = r + kNeighbourOffsets[k][0], cc = c + kNeighbourOffsets[k][1];
    if (rr < 0 || cc < 0 || rr >= mesh.rows || cc >= mesh.cols || !((mesh.nbr[i] >> k) & 1u))
      continue;
    const size_t j = static_cast<size_t>(rr) * mesh.cols + cc;
    const float* q = &scan.xyz[3 * j];
    const float dx = q[0] - p[0], dy = q[1] - p[1], dz = q[2] - p[2];
    const float dist = std::sqrt(dx * dx + dy * dy + dz * dz);
    if (!(dist < limit)) continue;
    near |= 1u << k;
    const float* nj = &normals.n[3 * j];
    const bool normals_agree = std::isfinite(ni[0]) && std::isfinite(nj[0]) &&
                               std::fabs(ni[0] * nj[0] + ni[1] * nj[1] + ni[2] * nj[2]) >
                                   params.min_normal_dot;
    const bool in_tangent_plane =
        !(dist > 0.0f) ||
        std::fabs((ni[0] * dx + ni[1] * dy + ni[2] * dz) / dist) < params.max_step_normal_dot;
    if (normals_agree && in_tangent_plane) primary |= 1u << k;
  }
}

void check_scan(const Scan& scan) {
  const PrzybylskiParams params;
  const Exec serial{Backend::Serial, 1};
  const Mesh mesh = build_mesh(serial, scan);
  const Normals normals = estimate_normals(serial, scan, mesh);
  const przybylski::EdgeMasks masks = przybylski::edge_masks(serial, scan, mesh, normals, params);
  ASSERT_EQ(masks.near.size(), scan.size());
  size_t wrong = 0, near_bits = 0, primary_bits = 0, dropped = 0;
  for (size_t i = 0; i < scan.size(); ++i) {
    unsigned near = 0, primary = 0;
    expected_bits(scan, mesh, normals, params, i, near, primary);
    near_bits += __builtin_popcount(near);
    primary_bits += __builtin_popcount(primary);
    dropped += __builtin_popcount(near & ~primary);
    if (masks.near[i] != near || masks.primary[i] != primary) {
      if (++wrong <= 5)
        ADD_FAILURE() << "vertex " << i << ": near " << int(masks.near[i]) << " (expected "
                      << near << "), primary " << int(masks.primary[i]) << " (expected "
                      << primary << ")";
    }
  }
  EXPECT_EQ(wrong, 0u);
  // The oracle is not vacuous: most edges pass, some fail conditions 3-4.
  EXPECT_GT(near_bits, 4 * scan.size());
  EXPECT_GT(dropped, 100u);
  EXPECT_GT(primary_bits, 2 * scan.size());
  // Every back-end and thread count gives the same masks.
  for (Exec exec : {Exec{Backend::Tbb, 2}, Exec{Backend::OpenMP, 2}, Exec{Backend::Tbb, 3}}) {
    const przybylski::EdgeMasks m = przybylski::edge_masks(exec, scan, mesh, normals, params);
    EXPECT_EQ(m.near, masks.near) << backend_name(exec.backend) << " x" << exec.threads;
    EXPECT_EQ(m.primary, masks.primary) << backend_name(exec.backend) << " x" << exec.threads;
  }
}

TEST(PrzybylskiEdgeMasks, OfficeBitsAreTheConditionsOfEveryEdge) { check_scan(simulate("office")); }

TEST(PrzybylskiEdgeMasks, DamagedRandomSceneBitsAreTheConditionsOfEveryEdge) {
  Scan scan = simulate("random");
  damage(scan);
  check_scan(scan);
}

}  // namespace
}  // namespace dualmap
