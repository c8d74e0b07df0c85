#include "host/seg/cupec/wave_cut.hpp"

#include "host/seg/cupec/cut_roles.hpp"
#include "host/seg/cupec/local_index.hpp"
#include "host/seg/cupec/min_cut.hpp"

#include <climits>
#include <utility>
#include <cmath>

namespace dualmap::cupec {
namespace {

// The mesh's triangles, identified as t = 2 * cell + (0 upper, 1 lower) with cell = r*cols+c:
//   upper(r,c) = (r,c) (r,c+1) (r+1,c+1)      lower(r,c) = (r,c) (r+1,c) (r+1,c+1)
// Around vertex v, wedge k is the triangle between neighbour directions k and k+1 (mod 6) of
// kNeighbourOffsets: 0 upper(r,c), 1 lower(r,c), 2 upper(r,c-1), 3 lower(r-1,c-1),
// 4 upper(r-1,c-1), 5 lower(r-1,c). Here every id is local (CutIndex, local_index.hpp): a
// triangle is 2 * (local id of its cell vertex (r,c)) + lower, and a vertex's neighbour in
// direction k is x.grid[l][k].

/// Triangle t's three edges (ends a[e], b[e]), the triangle across each (kNone outside the
/// grid or when its cell vertex is not in the index: then no corner of it is in G_i, as every
/// grid neighbour of a G_i vertex is in the index) and that triangle's corner off the edge.
/// Upper (r,c): across edge (r,c)-(r,c+1) lower(r-1,c) with corner (r-1,c), across
/// (r,c+1)-(r+1,c+1) lower(r,c+1) with (r+1,c+2), across (r,c)-(r+1,c+1) lower(r,c) with
/// (r+1,c). Lower (r,c): across (r,c)-(r+1,c) upper(r,c-1) with (r,c-1), across
/// (r+1,c)-(r+1,c+1) upper(r+1,c) with (r+2,c+1), across (r,c)-(r+1,c+1) upper(r,c) with
/// (r,c+1). The corners of t are in the index (t has a corner in G_i).
struct TriangleEdges {
  int32_t a[3], b[3], across[3], third[3];
  TriangleEdges(const CutIndex& x, int32_t t) {
    const int32_t lc = t >> 1;
    const std::array<int32_t, 6>& n = x.grid[lc];
    const uint8_t bounds = x.bounds[lc];
    if (!(t & 1)) {
      a[0] = lc, b[0] = n[0], a[1] = n[0], b[1] = n[1], a[2] = lc, b[2] = n[1];
      across[0] = (bounds & CutIndex::kFirstRow) || n[5] < 0 ? CutIndex::kNone : 2 * n[5] + 1;
      across[1] = (bounds & CutIndex::kLastCellColumn) || n[0] < 0 ? CutIndex::kNone : 2 * n[0] + 1;
      across[2] = t + 1;
      third[0] = n[5], third[1] = across[1] < 0 ? CutIndex::kNone : x.grid[n[0]][1], third[2] = n[2];
    } else {
      a[0] = lc, b[0] = n[2], a[1] = n[2], b[1] = n[1], a[2] = lc, b[2] = n[1];
      across[0] = (bounds & CutIndex::kFirstColumn) || n[3] < 0 ? CutIndex::kNone : 2 * n[3];
      across[1] = (bounds & CutIndex::kLastCellRow) || n[2] < 0 ? CutIndex::kNone : 2 * n[2];
      across[2] = t - 1;
      third[0] = n[3], third[1] = across[1] < 0 ? CutIndex::kNone : x.grid[n[2]][1], third[2] = n[0];
    }
  }
};

/// Marks the mesh edge between local neighbours a and b as cut (both directions).
void mark_cut(CutIndex& x, int32_t a, int32_t b) {
  for (int k = 0; k < 6; ++k)
    if (x.grid[a][k] == b) {
      x.cut[a] |= static_cast<uint8_t>(1u << k);
      x.cut[b] |= static_cast<uint8_t>(1u << (k + 3) % 6);
      return;
    }
}

/// Restores the per-scan scratch the cut used (s.cut_local.local_of) on every exit.
struct ReleaseIndex {
  State& s;
  ~ReleaseIndex() { release_cut_index(s); }
};

}  // namespace

CutKind cut_component(State& s, int32_t f, int32_t fp, int32_t ci, const std::vector<int32_t>& gi,
                      const Plane& sep, bool parallel, const Plane& plane_f,
                      const Plane& plane_fp, std::vector<int32_t>& moved) {
  std::vector<int32_t>& q = s.queue;

  if (parallel) {
    // Eq. (4) is undefined for parallel planes: keep in F'' ... G the vertices where F's
    // criterion (2) residual is not better, and give F those, connected to F, where it is.
    const CutRoles cut{s, f, fp, ci, sep};
    auto better = [&](int u) {
      return std::abs(s.distance(plane_f, u)) <= std::abs(s.distance(plane_fp, u));
    };
    s.visited.clear();
    q.clear();
    for (int32_t v : gi) {
      bool next_to_f = false;
      s.for_each_neighbour(v, [&](int u, int) { next_to_f |= s.seg[u] == f; });
      if (next_to_f && better(v)) s.visited.insert(v), q.push_back(v);
    }
    for (size_t h = 0; h < q.size(); ++h)
      s.for_each_neighbour(q[h], [&](int u, int) {
        if (cut.role(u) == kGi && !s.visited.contains(u) && better(u))
          s.visited.insert(u), q.push_back(u);
      });
    for (int32_t v : q) s.seg[v] = f, moved.push_back(v);
    return CutKind::Parallel;
  }

  // G_i, its mesh neighbours and the other corners of its grid triangles, with their roles,
  // sides, adjacency and region masks, in local ids (s.seg, s.in_g and s.comp stay fixed
  // until the vertices are moved at the end).
  build_cut_index(s, f, fp, ci, gi, sep);
  const ReleaseIndex release{s};
  CutIndex& x = s.cut_local;
  auto region_wedge = [&](int32_t l, int k) {  // k in -1 .. 5
    return (x.region[l] >> (k < 0 ? k + 6 : k) & 1) != 0;
  };

  // Alg. 2 line 12: B, the boundary of G_i — here the boundary cycles of the region H of
  // triangles around G_i, traced half-edge by half-edge. A boundary half-edge (v, k) has H on
  // wedge k and not on wedge k-1; its successor starts at w = v + d_k, turning clockwise.
  // Each cycle edge is classed F-F (on F's side of B), F''-F'' (F'''s side) or open; an open
  // run between an F-F arc and an F''-F'' arc is one of the report's "boundary segments which
  // connect F and F''" (the red and blue lines of Fig. 1(c)).
  std::vector<int32_t>& cycle = s.cycle;  // half-edges (local v) * 8 + k, cycle after cycle
  std::vector<int32_t>& runs = s.runs;    // connecting runs: (start, length) into cycle
  cycle.clear();
  runs.clear();
  auto edge_class = [&](int he) {  // of half-edge he = v * 8 + k: 0 open, 1 F-F, 2 F''-F''
    const int32_t v = he >> 3;
    const CutRole a = x.role_of(v), b = x.role_of(x.grid[v][he & 7]);
    if (a == b && a == kF) return 1;
    if (a == b && a == kF2) return 2;
    return 0;
  };
  const size_t step_limit = 6 * static_cast<size_t>(x.touched_end) + 6;
  for (int32_t v0 = 0; v0 < x.touched_end; ++v0) {
    // Boundary half-edges (v0, k0): H on wedge k0, not on wedge k0 - 1 (mod 6), lowest k0
    // first.
    const unsigned region = x.region[v0];
    for (unsigned starts = region & ~((region << 1 | region >> 5) & 63u); starts != 0;
         starts &= starts - 1) {
      const int k0 = __builtin_ctz(starts);
      if (x.he_seen[v0] >> k0 & 1) continue;
      const size_t start = cycle.size();
      int32_t v = v0;
      int k = k0;
      for (size_t steps = 0; steps < step_limit; ++steps) {
        x.he_seen[v] |= static_cast<uint8_t>(1u << k);
        cycle.push_back(v * 8 + k);
        // w, a corner of the H triangle on wedge k of v, is a mesh neighbour of a G_i vertex.
        const int32_t w = x.grid[v][k];
        if (w < 0) break;  // defensive (cannot happen, see above)
        int j = (k + 2) % 6;
        for (int turn = 0; turn < 6 && region_wedge(w, j - 1); ++turn) j = (j + 5) % 6;
        v = w, k = j;
        if (v == v0 && k == k0) break;
        if (x.he_seen[v] >> k & 1) break;  // defensive: never loop on a malformed boundary
      }
      // Runs of open edges between an F-F arc and an F''-F'' arc of this cycle.
      const size_t m = cycle.size() - start;
      size_t first_closed = m;
      for (size_t i = 0; i < m && first_closed == m; ++i)
        if (edge_class(cycle[start + i]) != 0) first_closed = i;
      if (first_closed == m) continue;  // no F or F'' arc on this cycle
      int prev_class = edge_class(cycle[start + first_closed]);
      size_t run_begin = 0, run_len = 0;
      for (size_t i = 1; i <= m; ++i) {
        const size_t idx = (first_closed + i) % m;
        const int he = cycle[start + idx];
        const int cls = edge_class(he);
        if (cls == 0) {
          if (run_len++ == 0) run_begin = idx;
          continue;
        }
        if (run_len > 0 && cls != prev_class) {
          // Copy the run contiguously (it may wrap around the cycle's end).
          const int32_t at = static_cast<int32_t>(cycle.size());
          for (size_t r = 0; r < run_len; ++r) cycle.push_back(cycle[start + (run_begin + r) % m]);
          runs.push_back(at);
          runs.push_back(static_cast<int32_t>(run_len));
        }
        run_len = 0;
        prev_class = cls;
      }
    }
  }

  // Not exactly one pair of boundary segments (G_i touches F or F'' along several arcs, or on
  // several boundary cycles): the report's two-segment wave does not apply; the same optimal
  // cut (same edge costs) is taken as a minimum F-F'' cut instead (min_cut.hpp).
  if (runs.size() != 4) {
    min_cut_indexed(s, f, moved);
    return CutKind::MinCut;
  }
  CutKind kind = CutKind::SeparationSide;
  {
    // Alg. 2 line 15: the optimal cut. Wave propagation (0-1 BFS) over the triangles of H from
    // the first boundary segment to the second; stepping from a triangle to its neighbour
    // crosses (cuts) their shared mesh edge at cost 0 when the separation plane separates the
    // edge's ends and 1 otherwise. Entering from the first segment and leaving through the
    // second cut those boundary edges too. The cheapest path is the cut E'.
    kind = CutKind::Wave;
    std::vector<int32_t>& dist = x.tri_dist;      // per local triangle, INT_MAX: unreached
    std::vector<int32_t>& parent = x.tri_parent;  // triangle reached from, -1 - he: entered
    dist.assign(2 * static_cast<size_t>(x.size()), INT_MAX);
    parent.resize(2 * static_cast<size_t>(x.size()));  // read only where dist is set
    x.cut.assign(static_cast<size_t>(x.size()), 0);
    std::vector<int32_t>& cur = s.bucket_now;     // triangles at distance d
    std::vector<int32_t>& nxt = s.bucket_next;    // triangles at distance d + 1
    cur.clear();
    nxt.clear();
    const int32_t src_at = runs[0], src_len = runs[1], dst_at = runs[2], dst_len = runs[3];
    for (int32_t i = 0; i < src_len; ++i) {
      const int he = cycle[src_at + i], v = he >> 3, k = he & 7;
      const int32_t t = x.wedge(v, k);
      const int c = x.cost(v, x.grid[v][k]);
      if (dist[t] <= c) continue;
      dist[t] = c, parent[t] = -1 - he;  // entered from outside through boundary half-edge he
      (c == 0 ? cur : nxt).push_back(t);
    }
    // The second boundary segment's triangles with the cost of leaving through their boundary
    // edge (t * 2 + cost). The wave stops once a level d is done and one of them has
    // dist + cost <= d: every triangle at distance <= d is then final (0-1 BFS: a level is
    // reached only from itself and the level before), its parent too (a parent changes only
    // with a strictly shorter distance), and any other exit costs more than d, so the choice
    // below (the first exit of least total) and the path back are those of the full wave.
    std::vector<int32_t>& exits = s.wave_exits;
    exits.clear();
    for (int32_t i = 0; i < dst_len; ++i) {
      const int he = cycle[dst_at + i], v = he >> 3, k = he & 7;
      exits.push_back(2 * x.wedge(v, k) + x.cost(v, x.grid[v][k]));
    }
    auto exit_within = [&](int32_t d) {
      for (int32_t e : exits)
        if (dist[e >> 1] <= d - (e & 1)) return true;
      return false;
    };
    int32_t d = 0;
    while (!cur.empty() || !nxt.empty()) {
      for (size_t h = 0; h < cur.size(); ++h) {
        const int32_t t = cur[h];
        if (dist[t] != d) continue;  // stale entry
        const TriangleEdges te(x, t);
        for (int e = 0; e < 3; ++e) {
          // The triangle across edge e is in H when its corners (the edge's ends and the
          // third) have no role kOther and one in G_i; then crossable (not an edge inside F or
          // inside F'') and the cost of crossing it.
          const int32_t to = te.across[e];
          if (to < 0) continue;
          const unsigned ca = x.code[te.a[e]], cb = x.code[te.b[e]], cc = x.code_of(te.third[e]);
          const unsigned ra = ca & 3u, rb = cb & 3u;
          const unsigned roles = 1u << ra | 1u << rb | 1u << (cc & 3u);
          if ((roles & (1u << kOther)) || !(roles & (1u << kGi))) continue;
          if (ra == rb && (ra == kF || ra == kF2)) continue;
          const int nd = d + ((ca ^ cb) & 4u ? 0 : 1);  // cost: 0 when the sides differ
          if (dist[to] <= nd) continue;
          dist[to] = nd, parent[to] = t;
          (nd == d ? cur : nxt).push_back(to);
        }
      }
      if (exit_within(d)) break;
      cur.clear();
      std::swap(cur, nxt);
      ++d;
    }
    int best = INT_MAX, best_he = -1;
    for (int32_t i = 0; i < dst_len; ++i) {
      const int32_t e = exits[i];
      if (dist[e >> 1] == INT_MAX) continue;
      const int total = dist[e >> 1] + (e & 1);
      if (total < best) best = total, best_he = cycle[dst_at + i];
    }
    if (best_he < 0) {
      kind = CutKind::SeparationSide;  // the segments are not joined through H
    } else {
      mark_cut(x, best_he >> 3, x.grid[best_he >> 3][best_he & 7]);
      int32_t t = x.wedge(best_he >> 3, best_he & 7);
      for (;;) {
        const int32_t p = parent[t];
        if (p < 0) {
          const int he = -1 - p;
          mark_cut(x, he >> 3, x.grid[he >> 3][he & 7]);
          break;
        }
        const TriangleEdges te(x, t);  // the edge shared by t and its parent p
        for (int e = 0; e < 3; ++e)
          if (te.across[e] == p) mark_cut(x, te.a[e], te.b[e]);
        t = p;
      }
    }
  }

  // Alg. 2 line 19: grow F into G_i until reaching the cut. Steps run along mesh edges of H
  // (an edge of G_i outside H could bypass the cut) that are not cut. When the wave found no
  // path (the segments are not joined through H) the cut is the set of edges the separation
  // plane crosses (all of cost 0). Every mesh neighbour of a G_i vertex is in the index.
  // Per local vertex v, as masks over the directions k (no branch per neighbour: these tests
  // go either way at random): `open`, the mesh edges (v, k) of H (wedge k or k - 1 in H) not
  // cut (Wave: not marked; otherwise the separation plane does not separate the ends), and
  // the local neighbours whose role is `r` (a kNone neighbour reads kOutsideCode, role kOther).
  const bool wave = kind == CutKind::Wave;
  auto open_edges = [&](int32_t v) -> unsigned {
    const unsigned reg = x.region[v];
    const unsigned open = x.mesh[v] & (reg | reg << 1 | reg >> 5) & 63u;
    if (wave) return open & ~static_cast<unsigned>(x.cut[v]);
    const unsigned cv = x.code[v];
    unsigned same_side = 0;
#pragma GCC unroll 6
    for (int k = 0; k < 6; ++k)
      same_side |= static_cast<unsigned>(((x.code_of(x.grid[v][k]) ^ cv) & 4u) == 0) << k;
    return open & same_side;
  };
  auto with_role = [&](int32_t v, unsigned r) {
    unsigned mask = 0;
#pragma GCC unroll 6
    for (int k = 0; k < 6; ++k)
      mask |= static_cast<unsigned>((x.code_of(x.grid[v][k]) & 3u) == r) << k;
    return mask;
  };
  std::vector<int32_t>& lq = x.queue;
  lq.clear();
  for (int32_t v : x.gi)
    if (open_edges(v) & with_role(v, kF)) x.visited[v] = 1, lq.push_back(v);
  for (size_t h = 0; h < lq.size(); ++h) {
    const int32_t v = lq[h];
    // Unvisited G_i neighbours (a kNone neighbour reads v itself: visited).
    unsigned fresh = 0;
#pragma GCC unroll 6
    for (int k = 0; k < 6; ++k) {
      const int32_t u = x.grid[v][k], w = u < 0 ? v : u;
      fresh |= static_cast<unsigned>(((x.code[w] & 3u) == kGi) & (x.visited[w] == 0)) << k;
    }
    for (unsigned m = fresh & open_edges(v); m != 0; m &= m - 1) {
      const int32_t u = x.grid[v][__builtin_ctz(m)];
      x.visited[u] = 1;
      lq.push_back(u);
    }
  }
  // The cut must separate F from F'' (Fig. 1(c)): when F, grown up to it, still touches F''
  // through an edge the cut does not cross, the dual path found does not close off G_i
  // (G_i pinched by other segments, a boundary segment next to the grid border) and the same
  // optimum is taken from the min-cut form instead.
  bool leaks = false;
  for (size_t h = 0; h < lq.size() && !leaks; ++h)
    leaks = (open_edges(lq[h]) & with_role(lq[h], kF2)) != 0;
  if (leaks) {
    min_cut_indexed(s, f, moved);
    return CutKind::MinCut;
  }
  // Alg. 2 line 20: these leave F' for F; the rest of G_i stays in F'.
  for (int32_t l : lq) {
    s.seg[x.vertex[l]] = f;
    moved.push_back(x.vertex[l]);
  }
  return kind;
}

}  // namespace dualmap::cupec
