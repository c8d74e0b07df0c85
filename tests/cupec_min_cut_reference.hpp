#pragma once
// Test reference for ExpandSegment's minimum cut (Alg. 2 line 15, host/seg/cupec/min_cut.*):
// the same max-flow (Dinic, unit capacities) as min_cut_indexed, step for step, on the scan's
// own arrays (s.seg, s.in_g, s.comp, the grid neighbours) instead of the cut's local index,
// with its flow, levels and arc pointers of its own (the product's State has none of them).
// CupecMinCut checks it against brute force on small grids and CupecLocalIndex checks
// min_cut_indexed against it on larger random scans, where brute force is out of reach.
#include <cstdint>
#include <vector>

#include "host/core/plane.hpp"
#include "host/seg/cupec/cut_roles.hpp"
#include "host/seg/cupec/state.hpp"

namespace dualmap::testutil {

/// Splits component `ci` of G (`gi`: its vertices; s.comp: component of every G vertex) between
/// F = segment f and F'' = the vertices of segment fp outside G by a minimum cut: sources are
/// F's vertices next to G_i, sinks the F'' vertices next to G_i, every mesh edge with an end in
/// G_i has capacity 1 when its ends lie on the same side of `sep` and 0 otherwise. F takes the
/// G_i vertices on the source side (reachable from F in the residual graph); they are set to f
/// in s.seg and appended to `moved`. Returns the cut's cost (the flow).
inline int min_cut_reference(cupec::State& s, int32_t f, int32_t fp, int32_t ci,
                             const std::vector<int32_t>& gi, const Plane& sep,
                             std::vector<int32_t>& moved) {
  using namespace cupec;
  std::vector<int8_t> flow_store(6 * s.n, 0);  // flow on directed edge (v, k) at 6 v + k
  int8_t* const flow_on = flow_store.data();
  const CutRoles g{s, f, fp, ci, sep};
  // Residual capacity of the directed edge (v, v + delta[k]): its cut cost (the capacity)
  // minus the flow already on it.
  auto residual = [&](int v, int k) {
    return g.cost(v, v + s.delta[k]) - flow_on[6 * static_cast<size_t>(v) + k];
  };
  // Sources: F's vertices next to G_i (F is one terminal, so edges inside F need no capacity).
  std::vector<int32_t>& sources = s.list_d;
  sources.clear();
  s.visited.clear();
  for (int32_t v : gi)
    s.for_each_neighbour(v, [&](int u, int) {
      if (g.role(u) == kF && s.visited.add(u)) sources.push_back(u);
    });
  // An edge the flow may use from v: into G_i, or from G_i into F'' (the sinks).
  auto usable = [&](int v, int u) {
    const CutRole ru = g.role(u);
    return ru == kGi || (ru == kF2 && g.role(v) == kGi);
  };
  std::vector<int32_t>& q = s.queue;
  StampMap<int32_t> level, arc;  // BFS level; current-arc pointer of each vertex in a phase
  level.resize(s.n);
  arc.resize(s.n);
  std::vector<int32_t>& path = s.list_e;
  int flow = 0;
  for (;;) {
    // Dinic phase 1: BFS levels from all sources over edges with residual capacity.
    level.clear();
    q.clear();
    for (int32_t v : sources) level.set(v, 0), q.push_back(v);
    bool reached = false;
    for (size_t h = 0; h < q.size(); ++h) {
      const int v = q[h];
      if (g.role(v) == kF2) continue;  // a sink: the path ends here
      const int32_t lv = level.get(v, 0);
      s.for_each_neighbour(v, [&](int u, int k) {
        if (level.has(u) || !usable(v, u) || residual(v, k) <= 0) return;
        level.set(u, lv + 1);
        q.push_back(u);
        reached |= g.role(u) == kF2;
      });
    }
    if (!reached) break;
    // Dinic phase 2: blocking flow by depth-first search along level + 1 edges, unit steps
    // (every capacity is 0 or 1), with a current-arc pointer per vertex.
    arc.clear();
    for (int32_t src : sources) {
      path.assign(1, src);
      while (!path.empty()) {
        const int v = path.back();
        if (path.size() > 1 && g.role(v) == kF2) {
          for (size_t i = 0; i + 1 < path.size(); ++i) {  // augment by 1 along the path
            const int a = path[i], b = path[i + 1];
            for (int k = 0; k < 6; ++k)
              if (a + s.delta[k] == b) {
                ++flow_on[6 * static_cast<size_t>(a) + k];
                --flow_on[6 * static_cast<size_t>(b) + (k + 3) % 6];
              }
          }
          ++flow;
          path.erase(path.begin() + 1, path.end());  // back to the source (size > 1 here)
          continue;
        }
        int k = arc.get(v, 0);
        const int32_t lv = level.get(v, -1);
        for (; k < 6; ++k) {
          if (!(s.nbr[v] >> k & 1)) continue;
          const int u = v + s.delta[k];
          if (level.get(u, -1) == lv + 1 && usable(v, u) && residual(v, k) > 0) break;
        }
        arc.set(v, k);
        if (k < 6) {
          path.push_back(v + s.delta[k]);
        } else {
          level.set(v, -2);  // dead end for the rest of this phase
          path.pop_back();
        }
      }
    }
  }
  // The source side of the minimum cut: G_i vertices reachable from F with residual capacity.
  // Alg. 2 line 19: F grows into these; the rest of G_i stays in F'.
  s.visited.clear();
  q.clear();
  for (int32_t v : sources) s.visited.insert(v), q.push_back(v);
  const size_t first_gi = q.size();
  for (size_t h = 0; h < q.size(); ++h) {
    const int v = q[h];
    s.for_each_neighbour(v, [&](int u, int k) {
      if (s.visited.contains(u) || g.role(u) != kGi || residual(v, k) <= 0) return;
      s.visited.insert(u);
      q.push_back(u);
    });
  }
  for (size_t h = first_gi; h < q.size(); ++h) {
    s.seg[q[h]] = f;
    moved.push_back(q[h]);
  }
  return flow;
}

}  // namespace dualmap::testutil
