#pragma once
// Alg. 2 line 15 of ARP3D.TR3: the roles of the vertices around a component G_i and the cut
// cost of a mesh edge, shared by the wave propagation (wave_cut.cpp) and its max-flow form
// (min_cut.cpp), so both search the same optimum.
#include <cstdint>

#include "host/core/plane.hpp"
#include "host/seg/cupec/state.hpp"

namespace dualmap::cupec {

struct CutRoles {
  State& s;
  int32_t f, fp, ci;  ///< segment F, segment F', component index of G_i in s.comp
  const Plane& sep;   ///< the separation plane of F and F' (eqs. 4-5)

  /// The role of v.
  CutRole role(int v) const {
    if (s.seg[v] == f) return kF;
    if (s.in_g.contains(v)) return s.comp.get(v, -1) == ci ? kGi : kOther;
    return s.seg[v] == fp ? kF2 : kOther;
  }
  /// Which side of the separation plane vertex v lies on.
  bool side(int v) const { return s.distance(sep, v) >= 0.0; }
  /// Cut cost of edge (a, b): 0 when the separation plane separates its ends, else 1.
  int cost(int a, int b) const { return side(a) != side(b) ? 0 : 1; }
};

}  // namespace dualmap::cupec
