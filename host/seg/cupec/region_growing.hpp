#pragma once
// Alg. 1 line 7 of ARP3D.TR3: grow a new segment from a seed over unassigned mesh neighbours.
#include <cstdint>
#include <vector>

#include "host/seg/cupec/state.hpp"

namespace dualmap::cupec {

/// Grows segment `id` from vertex `seed` (usable, unassigned): Alg. 1 lines 6-7, then the
/// least-squares refits (see region_growing.cpp). Only vertices with s.seg == 0 are considered
/// (line 7: "only the points which are not already assigned to a previously created segment").
/// On return the vertices are labelled id in s.seg and s.planes[id] / s.size[id] are set.
/// s.planes and s.size must already have an entry for id. `frontier` gets the segment's
/// vertices with a mesh neighbour in an earlier segment, in breadth-first order from the seed
/// (what expand_segment needs).
void grow_segment(State& s, int seed, int32_t id, std::vector<int32_t>& frontier);

}  // namespace dualmap::cupec
