#pragma once
// Alg. 1 line 7 of ARP3D.TR3: grow a new segment from a seed over unassigned mesh neighbours.
#include <cstdint>
#include <vector>

#include "host/seg/cupec/state.hpp"

namespace dualmap::cupec {

/// One segment grown by grow_members: its plane, its vertices in breadth-first order from the
/// seed and those of them with a mesh neighbour in an earlier segment (same order). The lists
/// point into s's growth scratch: valid until the next grow_members call.
struct GrownSegment {
  Plane plane;
  const int32_t* members = nullptr;
  size_t count = 0;
  const int32_t* frontier = nullptr;
  size_t frontier_count = 0;
};

/// grow_segment's growth alone: the same segment from `seed` (usable, kGrowFree), whose members
/// leave A in s.grow_status (kGrowAssigned) but not in s.seg, s.planes or s.size, which it
/// neither reads nor writes. So the growth of every segment is independent of what happens to
/// s.seg between the calls (ExpandSegment moves only assigned vertices: grow_pipeline.hpp).
GrownSegment grow_members(State& s, int seed);

/// Grows segment `id` from vertex `seed` (usable, unassigned): Alg. 1 lines 6-7, then the
/// least-squares refits (see region_growing.cpp). Only vertices with s.seg == 0 are considered
/// (line 7: "only the points which are not already assigned to a previously created segment").
/// On return the vertices are labelled id in s.seg and s.planes[id] / s.size[id] are set.
/// s.planes and s.size must already have an entry for id. `frontier` gets the segment's
/// vertices with a mesh neighbour in an earlier segment, in breadth-first order from the seed
/// (what expand_segment needs).
void grow_segment(State& s, int seed, int32_t id, std::vector<int32_t>& frontier);

}  // namespace dualmap::cupec
