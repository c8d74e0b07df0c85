#pragma once
// Alg. 3 of ARP3D.TR3, Connect: join the connected components of F'' into one.
#include <cstdint>
#include <vector>

#include "host/seg/cupec/state.hpp"

namespace dualmap::cupec {

/// Connect(F'', T) for F'' = the vertices of segment `fp` that are not in G (s.in_g), where
/// `g` lists G (Alg. 2 line 7). Finds the components of F'' that touch G, joins them by a
/// minimum spanning tree whose edge costs are shortest mesh-path lengths (hops) through G, and
/// adds each tree edge's path to F'' by removing its vertices from G (s.in_g).
/// Components that cannot be joined through G stay apart. Returns the number of components
/// of F'' found before joining (0 when F'' does not touch G).
/// `seeds_known`: s.list_d already holds the vertices of F'' next to G, in the order of a scan
/// of g's vertices and their neighbours (lowest direction first), s.comp mapping each to its
/// index and nothing else (expand_segment's growth of G collects them so); else found here.
int connect_components(State& s, int32_t fp, const std::vector<int32_t>& g, bool seeds_known = false);

}  // namespace dualmap::cupec
