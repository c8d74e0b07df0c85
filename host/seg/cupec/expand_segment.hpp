#pragma once
// Alg. 2 of ARP3D.TR3, ExpandSegment: expand a new segment F into its adjacent segments so that
// the boundary between them lies on their separation plane (eqs. (4)-(5)).
#include <cstdint>
#include <vector>

#include "host/seg/cupec/state.hpp"

namespace dualmap::cupec {

/// What one ExpandSegment call did (for tests and the benchmark's statistics).
struct ExpandStats {
  int neighbours = 0;    ///< segments taken from Q
  int grown = 0;         ///< of those, with a non-empty G
  int connected = 0;     ///< Connect calls that joined several components of F''
  int wave_cuts = 0;     ///< components split by the optimal cut
  int side_cuts = 0;     ///< components split by the separation plane's side (no cut found)
  int min_cuts = 0;      ///< components split by the minimum cut (min_cut.hpp)
  int parallel = 0;      ///< components split by criterion (2) (parallel planes)
  int taken = 0;         ///< vertices moved from neighbours into F
};

/// ExpandSegment(F, T) for segment `f`. `frontier`: F's vertices with a mesh neighbour in
/// another segment, in F's member order (the order Q and the per-neighbour lists follow; any
/// other members of F in the list change nothing, as they add nothing to Q). F's plane
/// s.planes[f] stays fixed during the expansion; the neighbours keep theirs.
ExpandStats expand_segment(State& s, int32_t f, const std::vector<int32_t>& frontier);

/// A second ExpandSegment pass, beyond the report, once Alg. 1 has assigned every point: every
/// segment of at least params.expand_min_size points, in creation order, runs expand_segment
/// again against all its neighbours (expand_segment.cpp says why). Returns the summed stats.
ExpandStats expand_again(State& s);

}  // namespace dualmap::cupec
