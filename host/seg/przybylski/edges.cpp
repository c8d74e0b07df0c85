// The per-edge conditions of §3 (stage 1's conditions 2-4, stage 4's distance limit) for every
// mesh edge. The edge length and the normals' dot product read the same from either end (the
// difference vector only changes sign, exactly), so each edge is measured once, by the vertex
// it leaves in a forward direction (k = 0, 1, 2: right, down-right, down), which also makes the
// tests of the far end (its own distance limit, condition 4 with its own normal). Three passes,
// one vertex per work item: limits, forward edges, then each vertex gathers its backward bits.
#include "host/seg/przybylski/edges.hpp"

#include <cmath>
#include <limits>

namespace dualmap::przybylski {
namespace {

/// Condition 2's limit at vertex i (max_step + max_step_rel * range), NaN when i is on no mesh
/// edge or is no valid point: every comparison with it fails, so i gets no bit.
float step_limit(const float* xyz, const uint8_t* nbr, float ox, float oy, float oz,
                 const PrzybylskiParams& params, size_t i) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  if (nbr[i] == 0) return nan;
  const float px = xyz[3 * i], py = xyz[3 * i + 1], pz = xyz[3 * i + 2];
  if (!(std::isfinite(px) && std::isfinite(py) && std::isfinite(pz))) return nan;
  const float range = std::sqrt((px - ox) * (px - ox) + (py - oy) * (py - oy) +
                                (pz - oz) * (pz - oz));
  return params.max_step + params.max_step_rel * range;
}

/// The forward edges of vertex i: its own bits k = 0..2 (returned in near_mask, primary_mask)
/// and, for each far end j, the bits j gets for the edge back to i (back: near in bits 0-2,
/// primary in bits 3-5, bit k standing for the edge of direction k). Plain arithmetic; the
/// masks are built in registers and stored once.
void forward_edges(const float* xyz, const float* nrm, const uint8_t* nbr, const float* limit,
                   int rows, int cols, const PrzybylskiParams& params, size_t i,
                   uint8_t& near_mask, uint8_t& primary_mask, uint8_t& back) {
  unsigned near_i = 0, primary_i = 0, near_j = 0, primary_j = 0;
  const float min_normal_dot = params.min_normal_dot;
  const float max_step_normal_dot = params.max_step_normal_dot;
  const int r = static_cast<int>(i / static_cast<size_t>(cols));
  const int c = static_cast<int>(i % static_cast<size_t>(cols));
  const float li = limit[i];
  for (int k = 0; k < 3; ++k) {
    const int rr = r + kNeighbourOffsets[k][0], cc = c + kNeighbourOffsets[k][1];
    if (rr >= rows || cc >= cols) continue;  // forward offsets are >= 0
    const size_t j = static_cast<size_t>(rr) * static_cast<size_t>(cols) + static_cast<size_t>(cc);
    const float lj = limit[j];
    // Each end tests the edge only if the edge is in its mesh neighbours and it is valid.
    const bool at_i = ((nbr[i] >> k) & 1u) && !std::isnan(li);
    const bool at_j = ((nbr[j] >> (k + 3)) & 1u) && !std::isnan(lj);
    if (!at_i && !at_j) continue;
    const float dx = xyz[3 * j] - xyz[3 * i], dy = xyz[3 * j + 1] - xyz[3 * i + 1],
                dz = xyz[3 * j + 2] - xyz[3 * i + 2];
    const float dist = std::sqrt(dx * dx + dy * dy + dz * dz);
    const float* ni = &nrm[3 * i];
    const float* nj = &nrm[3 * j];
    // Condition 3, the same from both ends (products commute, the sum runs in the same order).
    const float dot_n = ni[0] * nj[0] + ni[1] * nj[1] + ni[2] * nj[2];
    const bool normals = std::isfinite(ni[0]) & std::isfinite(nj[0]) &
                         (std::fabs(dot_n) > min_normal_dot);
    // Condition 4 with each end's normal (a duplicate point has no step); seen from j the step
    // is -d, which only flips the sign under the fabs.
    const bool flat_step = !(dist > 0.0f);
    const bool tangent_i =
        flat_step | (std::fabs((ni[0] * dx + ni[1] * dy + ni[2] * dz) / dist) < max_step_normal_dot);
    const bool tangent_j =
        flat_step | (std::fabs((nj[0] * dx + nj[1] * dy + nj[2] * dz) / dist) < max_step_normal_dot);
    // Condition 2 with each end's limit (NaN: an invalid end fails).
    const bool close_i = at_i & (dist < li), close_j = at_j & (dist < lj);
    near_i |= static_cast<unsigned>(close_i) << k;
    primary_i |= static_cast<unsigned>(close_i & normals & tangent_i) << k;
    near_j |= static_cast<unsigned>(close_j) << k;
    primary_j |= static_cast<unsigned>(close_j & normals & tangent_j) << k;
  }
  near_mask = static_cast<uint8_t>(near_i);
  primary_mask = static_cast<uint8_t>(primary_i);
  back = static_cast<uint8_t>(near_j | (primary_j << 3));
}

}  // namespace

EdgeMasks edge_masks(const Exec& exec, const Scan& scan, const Mesh& mesh, const Normals& normals,
                     const PrzybylskiParams& params) {
  const size_t n = scan.size();
  EdgeMasks m;
  m.near.resize(n);
  m.primary.resize(n);
  if (n == 0) return m;
  const Eigen::Vector3f o = sensor_origin(scan);
  const float* xyz = scan.xyz.data();
  const float* nrm = normals.n.data();
  const uint8_t* nbr = mesh.nbr.data();
  const int rows = mesh.rows, cols = mesh.cols;
  // Scratch kept across calls on the calling thread (read and written by the work items).
  static thread_local std::vector<float> limit;
  static thread_local std::vector<uint8_t> back;
  limit.resize(n);
  back.resize(n);
  // Work items run on other threads too: they must use these pointers, not the thread_locals.
  float* const lim = limit.data();
  uint8_t* const bk = back.data();
  parallel_for(exec, n, [&](size_t i) {
    lim[i] = step_limit(xyz, nbr, o.x(), o.y(), o.z(), params, i);
  });
  parallel_for(exec, n, [&](size_t i) {
    forward_edges(xyz, nrm, nbr, lim, rows, cols, params, i, m.near[i], m.primary[i], bk[i]);
  });
  // Each vertex takes the bits its backward neighbours (directions k + 3) made for it.
  parallel_for(exec, n, [&](size_t j) {
    const int r = static_cast<int>(j / static_cast<size_t>(cols));
    const int c = static_cast<int>(j % static_cast<size_t>(cols));
    unsigned near_bits = m.near[j], primary_bits = m.primary[j];
    for (int k = 0; k < 3; ++k) {
      const int rr = r - kNeighbourOffsets[k][0], cc = c - kNeighbourOffsets[k][1];
      if (rr < 0 || cc < 0) continue;
      const uint8_t b = bk[static_cast<size_t>(rr) * static_cast<size_t>(cols) + cc];
      near_bits |= ((b >> k) & 1u) << (k + 3);
      primary_bits |= ((b >> (k + 3)) & 1u) << (k + 3);
    }
    m.near[j] = static_cast<uint8_t>(near_bits);
    m.primary[j] = static_cast<uint8_t>(primary_bits);
  });
  return m;
}

}  // namespace dualmap::przybylski
