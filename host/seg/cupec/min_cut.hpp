#pragma once
// Alg. 2 line 15 of ARP3D.TR3 for a component G_i whose boundary does not consist of exactly
// one F arc and one F'' arc: the same optimal cut (edge cost 0 across the separation plane, 1
// otherwise) as a minimum F-F'' cut of the vertex graph, by maximum flow. With two boundary
// segments the report's wave propagation (wave_cut.cpp) finds this cut as a shortest path in
// the planar dual; a G_i touching F or F'' along several arcs, or on several boundary cycles,
// has no such pair, and max-flow / min-cut is the form of the same optimum that needs none.
#include <cstdint>
#include <vector>

#include "host/core/plane.hpp"
#include "host/seg/cupec/state.hpp"

namespace dualmap::cupec {

/// Splits component `ci` of G (`gi`: its vertices; s.comp: component of every G vertex) between
/// F = segment f and F'' = the vertices of segment fp outside G by a minimum cut: sources are
/// F's vertices next to G_i, sinks the F'' vertices next to G_i, every mesh edge with an end in
/// G_i has capacity 1 when its ends lie on the same side of `sep` and 0 otherwise. F takes the
/// G_i vertices on the source side (reachable from F in the residual graph); they are set to f
/// in s.seg and appended to `moved`. Returns the cut's cost (the flow).
int min_cut_component(State& s, int32_t f, int32_t fp, int32_t ci, const std::vector<int32_t>& gi,
                      const Plane& sep, std::vector<int32_t>& moved);

/// min_cut_component on the local index s.cut_local of the component (build_cut_index with the
/// same f, fp, ci, gi and sep): the same flow, the same vertices moved in the same order.
int min_cut_indexed(State& s, int32_t f, std::vector<int32_t>& moved);

}  // namespace dualmap::cupec
