// The per-edge conditions of §3 (stage 1's conditions 2-4, stage 4's distance limit) for every
// mesh edge, one vertex per work item.
#include "host/seg/przybylski/edges.hpp"

#include <cmath>

namespace dualmap::przybylski {
namespace {

/// The two masks of vertex i (row r, column c): plain arithmetic on the raw arrays.
void vertex_masks(const float* xyz, const float* nrm, const uint8_t* nbr, int rows, int cols,
                  float ox, float oy, float oz, const PrzybylskiParams& params, size_t i,
                  uint8_t& near_mask, uint8_t& primary_mask) {
  // Masks built in registers and stored once (a store through uint8_t& may alias anything,
  // so storing bit by bit made the compiler reload every input after each bit).
  unsigned near_out = 0, primary_out = 0;
  near_mask = primary_mask = 0;
  const uint8_t bits = nbr[i];
  if (bits == 0) return;
  const float min_normal_dot = params.min_normal_dot;
  const float max_step_normal_dot = params.max_step_normal_dot;
  const float px = xyz[3 * i], py = xyz[3 * i + 1], pz = xyz[3 * i + 2];
  if (!(std::isfinite(px) && std::isfinite(py) && std::isfinite(pz))) return;
  const float nx = nrm[3 * i], ny = nrm[3 * i + 1], nz = nrm[3 * i + 2];
  const bool has_normal = std::isfinite(nx);
  const float range = std::sqrt((px - ox) * (px - ox) + (py - oy) * (py - oy) +
                                (pz - oz) * (pz - oz));
  const float max_step = params.max_step + params.max_step_rel * range;
  const int r = static_cast<int>(i / static_cast<size_t>(cols));
  const int c = static_cast<int>(i % static_cast<size_t>(cols));
  for (int k = 0; k < 6; ++k) {
    if (!(bits & (1u << k))) continue;
    const int rr = r + kNeighbourOffsets[k][0], cc = c + kNeighbourOffsets[k][1];
    if (rr < 0 || cc < 0 || rr >= rows || cc >= cols) continue;
    const size_t j = static_cast<size_t>(rr) * static_cast<size_t>(cols) + static_cast<size_t>(cc);
    const float dx = xyz[3 * j] - px, dy = xyz[3 * j + 1] - py, dz = xyz[3 * j + 2] - pz;
    const float dist = std::sqrt(dx * dx + dy * dy + dz * dz);
    // The conditions as flags, combined without branches (a mispredicted branch per edge
    // cost more than computing all three).
    const bool near = dist < max_step;  // condition 2 (NaN: an invalid neighbour fails)
    const float dot_n = nx * nrm[3 * j] + ny * nrm[3 * j + 1] + nz * nrm[3 * j + 2];
    const bool normals = has_normal & std::isfinite(nrm[3 * j]) &
                         (std::fabs(dot_n) > min_normal_dot);  // condition 3
    // Condition 4: the step stays near the tangent plane (a duplicate point has no step).
    const bool tangent = !(dist > 0.0f) |
                         (std::fabs((nx * dx + ny * dy + nz * dz) / dist) < max_step_normal_dot);
    near_out |= static_cast<unsigned>(near) << k;
    primary_out |= static_cast<unsigned>(near & normals & tangent) << k;
  }
  near_mask = static_cast<uint8_t>(near_out);
  primary_mask = static_cast<uint8_t>(primary_out);
}

}  // namespace

EdgeMasks edge_masks(const Exec& exec, const Scan& scan, const Mesh& mesh, const Normals& normals,
                     const PrzybylskiParams& params) {
  const size_t n = scan.size();
  EdgeMasks m;
  m.near.assign(n, 0);
  m.primary.assign(n, 0);
  const Eigen::Vector3f o = sensor_origin(scan);
  const float* xyz = scan.xyz.data();
  const float* nrm = normals.n.data();
  const uint8_t* nbr = mesh.nbr.data();
  parallel_for(exec, n, [&](size_t i) {
    vertex_masks(xyz, nrm, nbr, mesh.rows, mesh.cols, o.x(), o.y(), o.z(), params, i, m.near[i],
                 m.primary[i]);
  });
  return m;
}

}  // namespace dualmap::przybylski
