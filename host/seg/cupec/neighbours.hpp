#pragma once
// The mesh-neighbour loop of the BFS passes of Alg. 2-3 (ExpandSegment's growth of G and its
// components, Connect's flood and its BFS through G): State::for_each_neighbour with the
// common case, a vertex with all six mesh neighbours, written out. The set-bit loop ends after
// a data-dependent number of steps, a branch the processor often mispredicts (callgrind's
// branch simulation on table_scene_mug: that loop's exit was the single largest source of
// mispredicted branches in Alg. 2-3); a vertex inside a surface has all six. Same calls in
// the same order (directions lowest first) either way.
#include "host/seg/cupec/state.hpp"

namespace dualmap::cupec {

/// Calls f(u, k) for each mesh neighbour u of v, direction k lowest first (as
/// State::for_each_neighbour).
template <class F>
[[gnu::always_inline]] inline void for_each_neighbour_of(const State& s, int v, F&& f) {
  if (s.nbr[v] == 63u) {
    f(v + s.delta[0], 0);
    f(v + s.delta[1], 1);
    f(v + s.delta[2], 2);
    f(v + s.delta[3], 3);
    f(v + s.delta[4], 4);
    f(v + s.delta[5], 5);
    return;
  }
  s.for_each_neighbour(v, f);
}

}  // namespace dualmap::cupec
