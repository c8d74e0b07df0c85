// The per-edge conditions of §3 (stage 1's conditions 2-4, stage 4's distance limit) for every
// mesh edge. The edge length and the normals' dot product read the same from either end (the
// difference vector only changes sign, exactly), so each edge is measured once, by the vertex
// it leaves in a forward direction (k = 0, 1, 2: right, down-right, down), which also makes the
// tests of the far end (its own distance limit, condition 4 with its own normal). Three passes:
// limits (one vertex per work item), forward edges (one row per work item, one straight loop per
// direction), then each vertex gathers its backward bits.
#include "host/seg/przybylski/edges.hpp"

#include "host/seg/przybylski/tasks.hpp"

#include <algorithm>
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

/// The forward edges of direction K (0 right, 1 down-right, 2 down) leaving the vertices of
/// row r whose far end is in the grid: for each such vertex i and far end j = i + step, bit K of
/// i's near and primary masks and, for j, the bits it gets for the edge back to i (back: near
//// in bit K, primary in bit K + 3). A straight loop over the row with the conditions combined
/// without branches (an edge that neither end has gets no bit: each bit needs its end's at_*);
/// the arithmetic is the same per edge.
constexpr float kFloatMax = std::numeric_limits<float>::max();

template <int K>
void forward_row(const float* xyz, const float* nrm, const uint8_t* nbr, const float* limit,
                 int rows, int cols, const PrzybylskiParams& params, int r, uint8_t* near_mask,
                 uint8_t* primary_mask, uint8_t* back) {
  if (K >= 1 && r + 1 >= rows) return;
  const size_t step = K == 0 ? 1 : K == 1 ? static_cast<size_t>(cols) + 1 : static_cast<size_t>(cols);
  const int end = K == 2 ? cols : cols - 1;
  const float min_normal_dot = params.min_normal_dot;
  const float max_step_normal_dot = params.max_step_normal_dot;
  const size_t base = static_cast<size_t>(r) * static_cast<size_t>(cols);
  for (int c = 0; c < end; ++c) {
    const size_t i = base + static_cast<size_t>(c), j = i + step;
    const float li = limit[i], lj = limit[j];
    // Each end tests the edge only if the edge is in its mesh neighbours and it is valid.
    // (x == x: not NaN; |x| <= FLT_MAX: finite. Plain comparisons keep the loop branch-free.)
    const bool at_i = ((nbr[i] >> K) & 1u) & (li == li);
    const bool at_j = ((nbr[j] >> (K + 3)) & 1u) & (lj == lj);
    const float dx = xyz[3 * j] - xyz[3 * i], dy = xyz[3 * j + 1] - xyz[3 * i + 1],
                dz = xyz[3 * j + 2] - xyz[3 * i + 2];
    const float dist = std::sqrt(dx * dx + dy * dy + dz * dz);
    const float ni0 = nrm[3 * i], ni1 = nrm[3 * i + 1], ni2 = nrm[3 * i + 2];
    const float nj0 = nrm[3 * j], nj1 = nrm[3 * j + 1], nj2 = nrm[3 * j + 2];
    // Condition 3, the same from both ends (products commute, the sum runs in the same order).
    const float dot_n = ni0 * nj0 + ni1 * nj1 + ni2 * nj2;
    const bool normals = (std::fabs(ni0) <= kFloatMax) & (std::fabs(nj0) <= kFloatMax) &
                         (std::fabs(dot_n) > min_normal_dot);
    // Condition 4 with each end's normal (a duplicate point has no step); seen from j the step
    // is -d, which only flips the sign under the fabs.
    const bool flat_step = !(dist > 0.0f);
    const bool tangent_i =
        flat_step | (std::fabs((ni0 * dx + ni1 * dy + ni2 * dz) / dist) < max_step_normal_dot);
    const bool tangent_j =
        flat_step | (std::fabs((nj0 * dx + nj1 * dy + nj2 * dz) / dist) < max_step_normal_dot);
    // Condition 2 with each end's limit (NaN: an invalid end fails).
    const bool close_i = at_i & (dist < li), close_j = at_j & (dist < lj);
    near_mask[i] |= static_cast<uint8_t>(close_i << K);
    primary_mask[i] |= static_cast<uint8_t>((close_i & normals & tangent_i) << K);
    back[i] |= static_cast<uint8_t>((close_j << K) | ((close_j & normals & tangent_j) << (K + 3)));
  }
}

}  // namespace

EdgeMasks edge_masks(const Exec& exec, const Scan& scan, const Mesh& mesh, const Normals& normals,
                     const PrzybylskiParams& params) {
  EdgeMasks m;
  edge_masks(exec, scan, mesh, normals, params, m);
  return m;
}

void edge_masks(const Exec& exec, const Scan& scan, const Mesh& mesh, const Normals& normals,
                const PrzybylskiParams& params, EdgeMasks& m) {
  const size_t n = scan.size();
  m.near.resize(n);  // every byte is written below
  m.primary.resize(n);
  if (n == 0) return;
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
  // The forward edges, one row per work item (each writes only its row's masks).
  uint8_t* const near_mask = m.near.data();
  uint8_t* const primary_mask = m.primary.data();
  // (parallel_for_tasks: a parallel_for over 181 rows would be one chunk of the back-ends.)
  parallel_for_tasks(exec, static_cast<size_t>(rows), [&](size_t rr) {
    const int r = static_cast<int>(rr);
    const size_t base = rr * static_cast<size_t>(cols);
    std::fill(near_mask + base, near_mask + base + cols, uint8_t{0});
    std::fill(primary_mask + base, primary_mask + base + cols, uint8_t{0});
    std::fill(bk + base, bk + base + cols, uint8_t{0});
    forward_row<0>(xyz, nrm, nbr, lim, rows, cols, params, r, near_mask, primary_mask, bk);
    forward_row<1>(xyz, nrm, nbr, lim, rows, cols, params, r, near_mask, primary_mask, bk);
    forward_row<2>(xyz, nrm, nbr, lim, rows, cols, params, r, near_mask, primary_mask, bk);
  });
  // Each vertex takes the bits its backward neighbours (directions k + 3) made for it, one row
  // per work item (the row and column known without a division per vertex).
  parallel_for_tasks(exec, static_cast<size_t>(rows), [&](size_t rr) {
    const size_t base = rr * static_cast<size_t>(cols);
    for (int c = 0; c < cols; ++c) {
      const size_t j = base + static_cast<size_t>(c);
      unsigned near_bits = near_mask[j], primary_bits = primary_mask[j];
      // k = 0 (left, c > 0), 1 (up-left, r > 0 and c > 0), 2 (up, r > 0).
      const uint8_t b0 = c > 0 ? bk[j - 1] : 0;
      const uint8_t b1 = rr > 0 && c > 0 ? bk[j - static_cast<size_t>(cols) - 1] : 0;
      const uint8_t b2 = rr > 0 ? bk[j - static_cast<size_t>(cols)] : 0;
      near_bits |= ((b0 & 1u) << 3) | (((b1 >> 1) & 1u) << 4) | (((b2 >> 2) & 1u) << 5);
      primary_bits |= (((b0 >> 3) & 1u) << 3) | (((b1 >> 4) & 1u) << 4) | (((b2 >> 5) & 1u) << 5);
      near_mask[j] = static_cast<uint8_t>(near_bits);
      primary_mask[j] = static_cast<uint8_t>(primary_bits);
    }
  });
}

}  // namespace dualmap::przybylski
