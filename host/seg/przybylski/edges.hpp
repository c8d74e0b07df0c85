#pragma once
// Per-edge tests of Przybylski & Putz §3 that depend only on the two vertices of a mesh edge,
// evaluated once for the whole scan (data-parallel, on the chosen back-end) so that the serial
// region growing of stages 1 and 4 only reads bits. Bit k of a mask stands for mesh neighbour k
// (kNeighbourOffsets order, as Mesh::nbr).
#include <cstdint>
#include <vector>

#include "host/seg/przybylski/przybylski.hpp"

namespace dualmap::przybylski {

struct EdgeMasks {
  /// Bit k: neighbour k is a mesh neighbour, valid, and closer to vertex i than the §3 distance
  /// limit max_step + max_step_rel * range(i) (condition 2, the limit taken at i).
  std::vector<uint8_t> near;
  /// Bit k: near, both vertices have a normal, |n_i . n_k| > min_normal_dot (condition 3) and
  /// |n_i . unit(p_k - p_i)| < max_step_normal_dot (condition 4), i being the current point.
  std::vector<uint8_t> primary;
};

/// The masks of every vertex of `scan` (mesh and normals of this scan), on exec's back-end; the
/// result does not depend on the back-end or thread count.
EdgeMasks edge_masks(const Exec& exec, const Scan& scan, const Mesh& mesh, const Normals& normals,
                     const PrzybylskiParams& params);
/// The same into `m`, its buffers reused.
void edge_masks(const Exec& exec, const Scan& scan, const Mesh& mesh, const Normals& normals,
                const PrzybylskiParams& params, EdgeMasks& m);

/// The index step to mesh neighbour k (kNeighbourOffsets order) of a rows x cols grid.
struct NeighbourSteps {
  long step[6];
  explicit NeighbourSteps(const Mesh& mesh) {
    for (int k = 0; k < 6; ++k)
      step[k] = kNeighbourOffsets[k][0] * static_cast<long>(mesh.cols) + kNeighbourOffsets[k][1];
  }
};

/// Calls f(j) for every neighbour j of vertex i whose bit is set in `bits` (a mask of i).
/// Bits in ascending k, as kNeighbourOffsets: six tests unrolled (most vertices have all six
/// bits set, so each test is predictable, where a loop over the set bits ends after a different
/// count at almost every vertex).
template <class F>
inline void for_each_masked(const NeighbourSteps& steps, size_t i, uint8_t bits, F&& f) {
#pragma GCC unroll 6
  for (int k = 0; k < 6; ++k)
    if (bits & (1u << k)) f(static_cast<size_t>(static_cast<long>(i) + steps.step[k]));
}

/// The same, the steps taken from `mesh`.
template <class F>
inline void for_each_masked(const Mesh& mesh, size_t i, uint8_t bits, F&& f) {
  for_each_masked(NeighbourSteps(mesh), i, bits, f);
}

}  // namespace dualmap::przybylski
