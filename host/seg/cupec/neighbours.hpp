#pragma once
// The mesh-neighbour loop of the BFS passes of Alg. 2-3 (ExpandSegment's growth of G and its
// components, Connect's flood and its BFS through G): State::for_each_neighbour with the
// common case, a vertex with all six mesh neighbours, written out. The set-bit loop ends after
// a data-dependent number of steps, a branch the processor often mispredicts (callgrind's
// branch simulation on table_scene_mug: that loop's exit was the single largest source of
// mispredicted branches in Alg. 2-3); a vertex inside a surface has all six. Same calls in
// the same order (directions lowest first) either way.
#include <bit>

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

/// The mesh neighbours u = v + delta[k] of v for which test(u) holds, as a mask (bit k),
/// all six tested without a branch: an absent neighbour reads v itself and is masked out, so
/// test must be free of side effects, valid on v, and branch-free itself (`&`, not `&&`).
/// For the BFS passes whose per-neighbour tests go either way at random (callgrind's branch
/// simulation): one test of the mask replaces up to six mispredictable branches.
template <class T>
[[gnu::always_inline]] inline unsigned neighbour_mask(const State& s, int v, T&& test) {
  const unsigned m = s.nbr[v];
  unsigned r = 0;
#pragma GCC unroll 6
  for (int k = 0; k < 6; ++k)
    r |= static_cast<unsigned>(test(v + (s.delta[k] & -static_cast<int>(m >> k & 1u)))) << k;
  return r & m;
}

/// Calls f(u, k) for the neighbours u = v + delta[k] of v whose bit k is set in mask, lowest
/// k first.
template <class F>
[[gnu::always_inline]] inline void for_each_in_mask(const State& s, int v, unsigned mask, F&& f) {
  for (; mask != 0; mask &= mask - 1) {
    const int k = std::countr_zero(mask);
    f(v + s.delta[k], k);
  }
}

}  // namespace dualmap::cupec
