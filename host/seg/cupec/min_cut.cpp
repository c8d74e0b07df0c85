#include "host/seg/cupec/min_cut.hpp"

#include "host/seg/cupec/cut_roles.hpp"
#include "host/seg/cupec/local_index.hpp"

namespace dualmap::cupec {

int min_cut_indexed(State& s, int32_t f, std::vector<int32_t>& moved) {
  // Dinic's max-flow on the local ids of s.cut_local (every vertex the flow reaches is in it:
  // G_i, and F and F'' next to G_i). tests/cupec_min_cut_reference.hpp runs the same steps on
  // the scan's arrays (the same sources, search order and cut), which the tests compare. A
  // neighbour outside the index is not in G_i: never usable.
  CutIndex& x = s.cut_local;
  const int32_t m = x.size();
  std::vector<int8_t>& flow = x.flow;
  flow.assign(6 * static_cast<size_t>(m), 0);
  auto residual = [&](int32_t v, int k) {  // cut cost of (v, its neighbour k) minus the flow
    return x.cost(v, x.grid[v][k]) - flow[6 * static_cast<size_t>(v) + k];
  };
  // Sources: F's vertices next to G_i.
  std::vector<int32_t>& sources = x.sources;
  sources.clear();
  std::fill(x.visited.begin(), x.visited.begin() + m, 0);
  for (int32_t v : x.gi)
    for (unsigned b = x.mesh[v]; b != 0; b &= b - 1) {
      const int32_t u = x.grid[v][__builtin_ctz(b)];
      if (x.role_of(u) == kF && !x.visited[u]) x.visited[u] = 1, sources.push_back(u);
    }
  auto usable = [&](int32_t v, int32_t u) {
    const CutRole ru = x.role_of(u);
    return ru == kGi || (ru == kF2 && x.role_of(v) == kGi);
  };
  std::vector<int32_t>& q = x.queue;
  std::vector<int32_t>& level = x.level;  // -1: none; -2: dead end in this phase
  std::vector<int32_t>& arc = x.arc;      // current-arc pointer of each vertex in this phase
  level.resize(static_cast<size_t>(m));
  arc.resize(static_cast<size_t>(m));
  std::vector<int32_t>& path = x.path;
  int total = 0;
  for (;;) {
    // Dinic phase 1: BFS levels from all sources over edges with residual capacity.
    std::fill(level.begin(), level.end(), -1);
    q.clear();
    for (int32_t v : sources) level[v] = 0, q.push_back(v);
    bool reached = false;
    for (size_t h = 0; h < q.size(); ++h) {
      const int32_t v = q[h];
      if (x.role_of(v) == kF2) continue;  // a sink: the path ends here
      for (unsigned b = x.mesh[v]; b != 0; b &= b - 1) {
        const int k = __builtin_ctz(b);
        const int32_t u = x.grid[v][k];
        if (u < 0 || level[u] != -1 || !usable(v, u) || residual(v, k) <= 0) continue;
        level[u] = level[v] + 1;
        q.push_back(u);
        reached |= x.role_of(u) == kF2;
      }
    }
    if (!reached) break;
    // Dinic phase 2: blocking flow by depth-first search along level + 1 edges, unit steps.
    std::fill(arc.begin(), arc.end(), 0);
    for (int32_t src : sources) {
      path.assign(1, src);
      while (!path.empty()) {
        const int32_t v = path.back();
        if (path.size() > 1 && x.role_of(v) == kF2) {
          for (size_t i = 0; i + 1 < path.size(); ++i) {  // augment by 1 along the path
            const int32_t a = path[i], b = path[i + 1];
            for (int k = 0; k < 6; ++k)
              if (x.grid[a][k] == b) {
                ++flow[6 * static_cast<size_t>(a) + k];
                --flow[6 * static_cast<size_t>(b) + (k + 3) % 6];
              }
          }
          ++total;
          path.resize(1);
          continue;
        }
        int k = arc[v];
        const int32_t lv = level[v];
        for (; k < 6; ++k) {
          if (!(x.mesh[v] >> k & 1)) continue;
          const int32_t u = x.grid[v][k];
          if (u >= 0 && level[u] == lv + 1 && usable(v, u) && residual(v, k) > 0) break;
        }
        arc[v] = k;
        if (k < 6) {
          path.push_back(x.grid[v][k]);
        } else {
          level[v] = -2;  // dead end for the rest of this phase
          path.pop_back();
        }
      }
    }
  }
  // The source side of the minimum cut: G_i vertices reachable from F with residual capacity.
  // Alg. 2 line 19: F grows into these; the rest of G_i stays in F'.
  std::fill(x.visited.begin(), x.visited.begin() + m, 0);
  q.clear();
  for (int32_t v : sources) x.visited[v] = 1, q.push_back(v);
  const size_t first_gi = q.size();
  for (size_t h = 0; h < q.size(); ++h) {
    const int32_t v = q[h];
    for (unsigned b = x.mesh[v]; b != 0; b &= b - 1) {
      const int k = __builtin_ctz(b);
      const int32_t u = x.grid[v][k];
      if (u < 0 || x.visited[u] || x.role_of(u) != kGi || residual(v, k) <= 0) continue;
      x.visited[u] = 1;
      q.push_back(u);
    }
  }
  for (size_t h = first_gi; h < q.size(); ++h) {
    s.seg[x.vertex[q[h]]] = f;
    moved.push_back(x.vertex[q[h]]);
  }
  return total;
}

}  // namespace dualmap::cupec
