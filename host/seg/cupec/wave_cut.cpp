#include "host/seg/cupec/wave_cut.hpp"

#include "host/seg/cupec/cut_roles.hpp"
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
// 4 upper(r-1,c-1), 5 lower(r-1,c).
constexpr int kWedgeCell[6][2] = {{0, 0}, {0, 0}, {0, -1}, {-1, -1}, {-1, -1}, {-1, 0}};
constexpr int kWedgeLower[6] = {0, 1, 0, 1, 0, 1};

struct Cut : CutRoles {
  /// An edge the cut may cross: not inside F and not inside F''.
  bool crossable(int a, int b) const {
    const CutRole ra = role(a), rb = role(b);
    return !(ra == rb && (ra == kF || ra == kF2));
  }
  /// Triangle id of wedge k (0..5) at v, -1 when outside the grid or not a valid mesh
  /// triangle (s.wedges holds both tests per vertex).
  int wedge(int v, int k) const {
    if (!(s.wedges[v] >> k & 1)) return -1;
    const int cell = v + kWedgeCell[k][0] * s.cols + kWedgeCell[k][1];
    return 2 * cell + kWedgeLower[k];
  }
  void corners(int t, int out[3]) const {
    const int cell = t >> 1;
    out[0] = cell;
    out[1] = (t & 1) ? cell + s.cols : cell + 1;
    out[2] = cell + s.cols + 1;
  }
  /// Region H: valid triangles with all corners in F, F'' or G_i and at least one in G_i.
  bool in_region(int t) const {
    if (t < 0) return false;
    int v[3];
    corners(t, v);
    bool has_gi = false;
    for (int x : v) {
      const CutRole r = role(x);
      if (r == kOther) return false;
      has_gi |= r == kGi;
    }
    return has_gi;
  }
  bool region_wedge_computed(int v, int k) const { return in_region(wedge(v, k)); }
  /// Whether wedge k (mod 6) of v is a triangle of H: from s.region_cache where cut_component
  /// filled it for v (the same value, one load), else computed.
  bool region_wedge(int v, int k) const {
    k += k < 0 ? 6 : 0;  // callers pass k in -1 .. 5 (a direction or the one before it)
    const uint8_t m = s.region_cache[v];
    return m != State::kNoCachedRegion ? (m >> k & 1) != 0 : region_wedge_computed(v, k);
  }
  /// Fills s.region_cache for G_i's vertices and their neighbours, which must be in `touched`
  /// with their roles cached and their region_cache at 0. Every triangle of H has a corner in
  /// G_i: for each vertex g of G_i and each wedge k of g that is a mesh triangle, the triangle
  /// (g, a = g + delta[k], b = g + delta[k+1]) is in H when neither a nor b is kOther, and it
  /// is wedge k of g, wedge k+2 of a and wedge k+4 of b (mod 6: the six directions go round a
  /// hexagon, delta[k+1] - delta[k] = delta[k+2]). So each bit is the one region_wedge_computed
  /// gives, found from G_i alone. (A corner outside `touched` keeps kNoCachedRegion: OR-ing
  /// bits into 0xFF leaves it, and region_wedge computes it; a mesh triangle's corners with
  /// normals are mesh neighbours of each other, so it does not happen.)
  void cache_regions(const std::vector<int32_t>& gi) const {
    static constexpr uint8_t kBit[10] = {1, 2, 4, 8, 16, 32, 1, 2, 4, 8};  // 1 << (k mod 6)
    for (int32_t g : gi)
      for (unsigned m = s.wedges[g] & 63u; m != 0; m &= m - 1) {
        const int k = __builtin_ctz(m);
        const int a = g + s.delta[k], b = g + s.delta[k == 5 ? 0 : k + 1];
        if (role(a) == kOther || role(b) == kOther) continue;
        s.region_cache[g] |= kBit[k];
        s.region_cache[a] |= kBit[k + 2];
        s.region_cache[b] |= kBit[k + 4];
      }
  }
  /// Edges of triangle t with the triangle across each (-1 outside the grid).
  void edges(int t, int a[3], int b[3], int across[3]) const {
    const int cell = t >> 1, r = cell / s.cols, c = cell % s.cols, C = s.cols;
    auto id = [&](int rr, int cc, int lower) {
      return (rr < 0 || cc < 0 || rr >= s.rows - 1 || cc >= s.cols - 1) ? -1
                                                                         : 2 * (rr * C + cc) + lower;
    };
    if (!(t & 1)) {  // upper: (r,c) (r,c+1) (r+1,c+1)
      a[0] = cell, b[0] = cell + 1, across[0] = id(r - 1, c, 1);
      a[1] = cell + 1, b[1] = cell + C + 1, across[1] = id(r, c + 1, 1);
      a[2] = cell, b[2] = cell + C + 1, across[2] = id(r, c, 1);
    } else {  // lower: (r,c) (r+1,c) (r+1,c+1)
      a[0] = cell, b[0] = cell + C, across[0] = id(r, c - 1, 0);
      a[1] = cell + C, b[1] = cell + C + 1, across[1] = id(r + 1, c, 0);
      a[2] = cell, b[2] = cell + C + 1, across[2] = id(r, c, 0);
    }
  }
};

/// Canonical bit for the undirected edge (v, v + delta[k]) in s.cut_mask.
void edge_bit(const State& s, int v, int k, int& lo, int& bit) {
  if (k < 3) {
    lo = v, bit = k;
  } else {
    lo = v + s.delta[k], bit = k - 3;
  }
}

int neighbour_dir(const State& s, int a, int b) {
  for (int k = 0; k < 6; ++k)
    if (a + s.delta[k] == b) return k;
  return -1;
}

}  // namespace

CutKind cut_component(State& s, int32_t f, int32_t fp, int32_t ci, const std::vector<int32_t>& gi,
                      const Plane& sep, bool parallel, const Plane& plane_f,
                      const Plane& plane_fp, std::vector<int32_t>& moved) {
  Cut cut{{s, f, fp, ci, sep}};
  std::vector<int32_t>& q = s.queue;

  if (parallel) {
    // Eq. (4) is undefined for parallel planes: keep in F'' ... G the vertices where F's
    // criterion (2) residual is not better, and give F those, connected to F, where it is.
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

  // Alg. 2 line 12: B, the boundary of G_i — here the boundary cycles of the region H of
  // triangles around G_i, traced half-edge by half-edge. A boundary half-edge (v, k) has H on
  // wedge k and not on wedge k-1; its successor starts at w = v + d_k, turning clockwise.
  // Each cycle edge is classed F-F (on F's side of B), F''-F'' (F'''s side) or open; an open
  // run between an F-F arc and an F''-F'' arc is one of the report's "boundary segments which
  // connect F and F''" (the red and blue lines of Fig. 1(c)).
  std::vector<int32_t>& cycle = s.cycle;  // half-edges v * 8 + k, cycle after cycle
  std::vector<int32_t>& runs = s.runs;    // connecting runs: (start, length) into cycle
  cycle.clear();
  runs.clear();
  std::vector<int32_t>& touched = s.cut_touched;  // min_cut_component uses the list_* scratch
  touched.clear();
  s.visited.clear();
  // G_i and its neighbours, in this order (the boundary cycles are found in it), each with
  // its role and side cached as it is listed (read many times below, looked up once each:
  // s.seg, s.in_g and s.comp stay fixed until the vertices are moved at the end; a vertex of
  // G_i is kGi) and its region mask zeroed for cache_regions.
  for (int32_t g : gi) {
    if (s.visited.add(g)) {
      touched.push_back(g);
      s.role_cache[g] = static_cast<uint8_t>(kGi | (cut.compute_side(g) ? 4 : 0));
      s.region_cache[g] = 0;
    }
    s.for_each_neighbour(g, [&](int u, int) {
      if (!s.visited.add(u)) return;
      touched.push_back(u);
      s.role_cache[u] = static_cast<uint8_t>(cut.compute_role(u) | (cut.compute_side(u) ? 4 : 0));
      s.region_cache[u] = 0;
    });
  }
  // Which of their six wedges are triangles of H (the boundary trace and the growth below
  // test each several times; every vertex they test is in `touched`).
  cut.cache_regions(gi);
  struct Uncache {
    State& s;
    const std::vector<int32_t>& v;
    ~Uncache() {
      for (int32_t x : v) s.role_cache[x] = State::kNoCachedRole, s.region_cache[x] = State::kNoCachedRegion;
    }
  } uncache{s, touched};
  auto edge_class = [&](int he) {  // of half-edge he = v * 8 + k: 0 open, 1 F-F, 2 F''-F''
    const int v = he >> 3;
    const CutRole a = cut.role(v), b = cut.role(v + s.delta[he & 7]);
    if (a == b && a == kF) return 1;
    if (a == b && a == kF2) return 2;
    return 0;
  };
  const size_t step_limit = 6 * touched.size() + 6;
  for (int32_t v0 : touched) {
    // Boundary half-edges (v0, k0): H on wedge k0, not on wedge k0 - 1 (mod 6), lowest k0
    // first (region_cache[v0] is a 6-bit mask: v0 is in touched).
    const unsigned region = s.region_cache[v0];
    for (unsigned starts = region & ~((region << 1 | region >> 5) & 63u); starts != 0;
         starts &= starts - 1) {
      const int k0 = __builtin_ctz(starts);
      if (s.he_seen[v0] >> k0 & 1) continue;
      const size_t start = cycle.size();
      int v = v0, k = k0;
      for (size_t steps = 0; steps < step_limit; ++steps) {
        s.he_seen[v] |= static_cast<uint8_t>(1u << k);
        cycle.push_back(v * 8 + k);
        const int w = v + s.delta[k];
        int j = (k + 2) % 6;
        for (int turn = 0; turn < 6 && cut.region_wedge(w, j - 1); ++turn) j = (j + 5) % 6;
        v = w, k = j;
        if (v == v0 && k == k0) break;
        if (s.he_seen[v] >> k & 1) break;  // defensive: never loop on a malformed boundary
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
  for (int32_t v : touched) s.he_seen[v] = 0;

  std::vector<int32_t>& marked = s.list_d;  // vertices whose cut_mask bits are set
  marked.clear();
  auto mark_cut = [&](int a, int b) {
    const int k = neighbour_dir(s, a, b);
    if (k < 0) return;
    int lo, bit;
    edge_bit(s, a, k, lo, bit);
    if (s.cut_mask[lo] == 0) marked.push_back(lo);
    s.cut_mask[lo] |= static_cast<uint8_t>(1u << bit);
  };
  auto is_cut = [&](int v, int k) {
    int lo, bit;
    edge_bit(s, v, k, lo, bit);
    return (s.cut_mask[lo] >> bit & 1) != 0;
  };

  // Not exactly one pair of boundary segments (G_i touches F or F'' along several arcs, or on
  // several boundary cycles): the report's two-segment wave does not apply; the same optimal
  // cut (same edge costs) is taken as a minimum F-F'' cut instead (min_cut.hpp).
  if (runs.size() != 4) {
    min_cut_component(s, f, fp, ci, gi, sep, moved);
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
    StampMap<State::TriReach>& reach = s.tri_reach;  // distance and parent per triangle
    reach.clear();
    constexpr State::TriReach kUnreached{INT_MAX, -1};
    std::vector<int32_t>& cur = s.bucket_now;   // triangles at distance d
    std::vector<int32_t>& nxt = s.bucket_next;  // triangles at distance d + 1
    cur.clear();
    nxt.clear();
    const int32_t src_at = runs[0], src_len = runs[1], dst_at = runs[2], dst_len = runs[3];
    for (int32_t i = 0; i < src_len; ++i) {
      const int he = cycle[src_at + i], v = he >> 3, k = he & 7;
      const int t = cut.wedge(v, k);
      const int c = cut.cost(v, v + s.delta[k]);
      if (reach.get(t, kUnreached).dist <= c) continue;
      reach.set(t, {c, -1 - he});  // entered from outside through boundary half-edge he
      (c == 0 ? cur : nxt).push_back(t);
    }
    // Across each edge e of triangle t (Cut::edges' order, without its divisions): the edge's
    // ends a[e], b[e], the triangle across and its corner not on the edge. Upper (r,c):
    // lower(r-1,c) with corner (r-1,c), lower(r,c+1) with (r+1,c+2), lower(r,c) with (r+1,c);
    // lower (r,c): upper(r,c-1) with (r,c-1), upper(r+1,c) with (r+2,c+1), upper(r,c) with
    // (r,c+1). The first two are outside the grid in row 0 / the last cell column (upper),
    // column 0 / the last cell row (lower); the third always exists.
    const int C = s.cols, last_row_cells = (s.rows - 2) * s.cols;
    const int end_a[2][3] = {{0, 1, 0}, {0, C, 0}}, end_b[2][3] = {{1, C + 1, C + 1}, {C, C + 1, C + 1}};
    const int third_corner[2][3] = {{-C, C + 2, C}, {-1, 2 * C + 1, 1}};
    int32_t d = 0;
    while (!cur.empty() || !nxt.empty()) {
      for (size_t h = 0; h < cur.size(); ++h) {
        const int t = cur[h];
        if (reach.get(t, kUnreached).dist != d) continue;  // stale entry
        const int cell = t >> 1, lower = t & 1;
        int across[3];
        if (!lower) {
          across[0] = cell >= C ? 2 * (cell - C) + 1 : -1;
          across[1] = (s.wedges[cell] & State::kLastCellColumn) ? -1 : 2 * (cell + 1) + 1;
          across[2] = t + 1;
        } else {
          across[0] = (s.wedges[cell] & State::kFirstColumn) ? -1 : 2 * (cell - 1);
          across[1] = cell < last_row_cells ? 2 * (cell + C) : -1;
          across[2] = t - 1;
        }
        for (int e = 0; e < 3; ++e) {
          // in_region(across[e]) from the corners: the triangle across edge e has the edge's
          // ends and the third corner (a valid id keeps it inside the grid). Then crossable
          // (not an edge inside F or inside F'') and the cost of crossing it.
          if (across[e] < 0) continue;
          const unsigned ca = cut.code(cell + end_a[lower][e]), cb = cut.code(cell + end_b[lower][e]),
                         cc = cut.code(cell + third_corner[lower][e]);
          const unsigned ra = ca & 3u, rb = cb & 3u;
          const unsigned roles = 1u << ra | 1u << rb | 1u << (cc & 3u);
          if ((roles & (1u << kOther)) || !(roles & (1u << kGi))) continue;
          if (ra == rb && (ra == kF || ra == kF2)) continue;
          const int nd = d + ((ca ^ cb) & 4u ? 0 : 1);  // cost: 0 when the sides differ
          if (reach.get(across[e], kUnreached).dist <= nd) continue;
          reach.set(across[e], {nd, t});
          (nd == d ? cur : nxt).push_back(across[e]);
        }
      }
      cur.clear();
      std::swap(cur, nxt);
      ++d;
    }
    int best = INT_MAX, best_he = -1;
    for (int32_t i = 0; i < dst_len; ++i) {
      const int he = cycle[dst_at + i], v = he >> 3, k = he & 7;
      const int t = cut.wedge(v, k);
      if (!reach.has(t)) continue;
      const int total = reach.get(t, kUnreached).dist + cut.cost(v, v + s.delta[k]);
      if (total < best) best = total, best_he = he;
    }
    if (best_he < 0) {
      kind = CutKind::SeparationSide;  // the segments are not joined through H
    } else {
      mark_cut(best_he >> 3, (best_he >> 3) + s.delta[best_he & 7]);
      int t = cut.wedge(best_he >> 3, best_he & 7);
      for (;;) {
        const int p = reach.get(t, kUnreached).parent;
        if (p < 0) {
          const int he = -1 - p;
          mark_cut(he >> 3, (he >> 3) + s.delta[he & 7]);
          break;
        }
        // The edge shared by t and its parent p.
        int a[3], b[3], across[3];
        cut.edges(t, a, b, across);
        for (int e = 0; e < 3; ++e)
          if (across[e] == p) mark_cut(a[e], b[e]);
        t = p;
      }
    }
  }

  // Alg. 2 line 19: grow F into G_i until reaching the cut. Steps run along mesh edges of H
  // (an edge of G_i outside H could bypass the cut) that are not cut. When the wave found no
  // path (the segments are not joined through H) the cut is the set of edges the separation
  // plane crosses (all of cost 0).
  auto blocked = [&](int v, int k) {
    if (kind == CutKind::Wave) return is_cut(v, k);
    return cut.cost(v, v + s.delta[k]) == 0;
  };
  auto h_edge = [&](int v, int k) { return cut.region_wedge(v, k) || cut.region_wedge(v, k - 1); };
  s.visited.clear();
  q.clear();
  for (int32_t v : gi) {
    bool reach = false;
    s.for_each_neighbour(v, [&](int u, int k) {
      reach |= s.seg[u] == f && !blocked(v, k) && h_edge(v, k);
    });
    if (reach) s.visited.insert(v), q.push_back(v);
  }
  for (size_t h = 0; h < q.size(); ++h) {
    const int v = q[h];
    s.for_each_neighbour(v, [&](int u, int k) {
      if (s.visited.contains(u) || cut.role(u) != kGi || blocked(v, k) || !h_edge(v, k)) return;
      s.visited.insert(u);
      q.push_back(u);
    });
  }
  // The cut must separate F from F'' (Fig. 1(c)): when F, grown up to it, still touches F''
  // through an edge the cut does not cross, the dual path found does not close off G_i
  // (G_i pinched by other segments, a boundary segment next to the grid border) and the same
  // optimum is taken from the min-cut form instead.
  bool leaks = false;
  for (size_t h = 0; h < q.size() && !leaks; ++h)
    s.for_each_neighbour(q[h], [&](int u, int k) {
      leaks |= cut.role(u) == kF2 && !blocked(q[h], k) && h_edge(q[h], k);
    });
  for (int32_t v : marked) s.cut_mask[v] = 0;
  if (leaks) {
    min_cut_component(s, f, fp, ci, gi, sep, moved);
    return CutKind::MinCut;
  }
  // Alg. 2 line 20: these leave F' for F; the rest of G_i stays in F'.
  for (int32_t v : q) s.seg[v] = f;
  moved.insert(moved.end(), q.begin(), q.end());
  return kind;
}

}  // namespace dualmap::cupec
