#pragma once
// Walking the implicit scan mesh (kernels/mesh.hpp): the up to 6 neighbours of a vertex.
#include <cstddef>
#include <cstdint>

#include "kernels/mesh.hpp"

namespace dualmap::przybylski {

/// Calls f(j) for every mesh neighbour j of vertex i = r * cols + c (bits of mesh.nbr[i]), in
/// kNeighbourOffsets order; for callers that walk rows and know r and c.
template <class F>
inline void for_each_neighbour(const Mesh& mesh, size_t i, int r, int c, F&& f) {
  const uint8_t bits = mesh.nbr[i];
  if (bits == 0) return;
  for (int k = 0; k < 6; ++k) {
    if (!(bits & (1u << k))) continue;
    const int rr = r + kNeighbourOffsets[k][0], cc = c + kNeighbourOffsets[k][1];
    if (rr < 0 || cc < 0 || rr >= mesh.rows || cc >= mesh.cols) continue;
    f(static_cast<size_t>(rr) * static_cast<size_t>(mesh.cols) + static_cast<size_t>(cc));
  }
}

/// Calls f(j) for every mesh neighbour j of vertex i (bits of mesh.nbr[i]).
template <class F>
inline void for_each_neighbour(const Mesh& mesh, size_t i, F&& f) {
  if (mesh.nbr[i] == 0) return;
  const int r = static_cast<int>(i / static_cast<size_t>(mesh.cols));
  const int c = static_cast<int>(i % static_cast<size_t>(mesh.cols));
  for_each_neighbour(mesh, i, r, c, f);
}

}  // namespace dualmap::przybylski
