#pragma once
// Alg. 2 lines 12-16 and 19 of ARP3D.TR3 for one connected component G_i of G: the optimal
// cut between F and F'' found by wave propagation, then growing F into G_i up to the cut.
#include <cstdint>
#include <vector>

#include "host/core/plane.hpp"
#include "host/seg/cupec/state.hpp"

namespace dualmap::cupec {

/// How a component was split (for tests and statistics).
enum class CutKind {
  Wave,           ///< the optimal cut from one F-F'' boundary segment to the other
  SeparationSide, ///< the wave found no path: cut = the edges the separation plane crosses
  MinCut,         ///< no single pair of boundary segments, or the wave's cut does not separate
                  ///< F from F'': the same optimal cut as a minimum cut (min_cut.hpp)
  Parallel,       ///< parallel planes: F takes the vertices where its criterion (2) is better
};

/// Splits component `ci` of G (s.comp holds every G vertex's component; `gi` lists this one's
/// vertices) between F = segment f and F'' = the vertices of fp not in G (s.in_g), and moves
/// F's part to F (s.seg = f), appending the moved vertices to `moved`.
/// `sep` is the separation plane of eqs. (4)-(5); `parallel` says it is undefined (F, F'
/// parallel), in which case `plane_f` / `plane_fp` decide by criterion (2).
CutKind cut_component(State& s, int32_t f, int32_t fp, int32_t ci, const std::vector<int32_t>& gi,
                      const Plane& sep, bool parallel, const Plane& plane_f,
                      const Plane& plane_fp, std::vector<int32_t>& moved);

}  // namespace dualmap::cupec
