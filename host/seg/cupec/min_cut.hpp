#pragma once
// Alg. 2 line 15 of ARP3D.TR3 for a component G_i whose boundary does not consist of exactly
// one F arc and one F'' arc: the same optimal cut (edge cost 0 across the separation plane, 1
// otherwise) as a minimum F-F'' cut of the vertex graph, by maximum flow. With two boundary
// segments the report's wave propagation (wave_cut.cpp) finds this cut as a shortest path in
// the planar dual; a G_i touching F or F'' along several arcs, or on several boundary cycles,
// has no such pair, and max-flow / min-cut is the form of the same optimum that needs none.
#include <cstdint>
#include <vector>

#include "host/seg/cupec/state.hpp"

namespace dualmap::cupec {

/// Splits the component G_i held by the local index s.cut_local (build_cut_index) between
/// F = segment f and F'' by a minimum cut: sources are F's vertices next to G_i, sinks the F''
/// vertices next to G_i, every mesh edge with an end in G_i has capacity 1 when its ends lie
/// on the same side of the separation plane and 0 otherwise. F takes the G_i vertices on the
/// source side (reachable from F in the residual graph); they are set to f in s.seg and
/// appended to `moved`. Returns the cut's cost (the flow). Tests: CupecMinCut (brute force on
/// small grids), CupecLocalIndex (the same cut as a max-flow on the scan's arrays,
/// tests/cupec_min_cut_reference.hpp).
int min_cut_indexed(State& s, int32_t f, std::vector<int32_t>& moved);

}  // namespace dualmap::cupec
