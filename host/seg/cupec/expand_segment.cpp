#include "host/seg/cupec/expand_segment.hpp"

#include "host/seg/cupec/connect.hpp"
#include "host/seg/cupec/neighbours.hpp"
#include "host/seg/cupec/wave_cut.hpp"

namespace dualmap::cupec {

ExpandStats expand_segment(State& s, int32_t f, const std::vector<int32_t>& frontier) {
  ExpandStats st;
  const Plane pf = s.planes[f];
  // Line 2: Q <- the segments adjacent to F. queued_seg keeps each segment from entering Q
  // twice, which also bounds the loop.
  std::vector<int32_t>& q_seg = s.seg_queue;
  q_seg.clear();
  s.queued_seg.clear();
  s.queued_seg.insert(f);
  // For each neighbour segment, the F vertices next to it, in frontier order (a linked list
  // per segment in s.link_*): line 5 starts G from these instead of scanning all of F's
  // frontier once per neighbour (hundreds of neighbours around a table top).
  s.link_head.clear();
  s.link_tail.clear();
  s.link_v.clear();
  s.link_next.clear();
  auto enqueue_neighbours = [&](int v) {
    // The neighbours in another segment than F, found without a branch per neighbour (v is
    // in F: an absent neighbour, read as v, is not one).
    const unsigned other = neighbour_mask(s, v, [&](int u) {
      const int32_t sg = s.seg[u];
      return static_cast<unsigned>(sg > 0) & static_cast<unsigned>(sg != f);
    });
    for_each_in_mask(s, v, other, [&](int u, int) {
      const int32_t sg = s.seg[u];
      if (s.queued_seg.add(sg)) q_seg.push_back(sg);
      const int32_t tail = s.link_tail.get(sg, -1);
      // v already ends sg's list (another of its neighbours is in sg): a second entry would
      // only repeat v's scan in line 5, which adds nothing the first did not.
      if (tail >= 0 && s.link_v[tail] == v) return;
      const int32_t at = static_cast<int32_t>(s.link_v.size());
      s.link_v.push_back(v);
      s.link_next.push_back(-1);
      if (tail < 0) s.link_head.set(sg, at);
      else s.link_next[tail] = at;
      s.link_tail.set(sg, at);
    });
  };
  for (int32_t v : frontier) enqueue_neighbours(v);
  std::vector<int32_t>& g = s.list_b;
  g.clear();  // in_g is empty on entry (at rest) and emptied before return
  std::vector<int32_t>& comp_verts = s.list_c;
  for (size_t qh = 0; qh < q_seg.size(); ++qh) {  // lines 3-4, 22: until Q is empty
    const int32_t fp = q_seg[qh];
    const Plane pfp = s.planes[fp];
    ++st.neighbours;
    // Line 5: grow F into F' by criterion (2) only. The pseudo-code says (2) and (3), the text
    // says (3) is left out "because normals are often corrupted by noise and, therefore,
    // including the condition (3) ... results in noisy segment boundaries"; we follow the text.
    for (int32_t v : g) s.in_g.erase(v);  // the last step's G (its other vertices left G)
    g.clear();
    // u is in F' and not (yet) in G: 0 or 1, for neighbour_mask (no branch per neighbour).
    auto in_f1_not_g = [&](int u) {
      return static_cast<unsigned>(s.seg[u] == fp) & (static_cast<unsigned>(s.in_g.contains(u)) ^ 1u);
    };
    for (int32_t at = s.link_head.get(fp, -1); at >= 0; at = s.link_next[at]) {
      const int32_t v = s.link_v[at];
      // The neighbours in F' and not in G as a mask (v is in F: an absent neighbour is none).
      const unsigned in_f1 = neighbour_mask(s, v, in_f1_not_g);
      for_each_in_mask(s, v, in_f1, [&](int u, int) {
        if (s.criterion2(pf, u)) s.in_g.insert(u), g.push_back(u);
      });
    }
    // The growth runs layer by layer (g is the BFS queue; layer d holds the vertices d mesh
    // steps from F). Beyond the report: G is bounded to the first params.expand_depth layers
    // when a vertex beyond them touches F'' (a neighbour in F' that fails criterion (2)).
    // Why: F's plane runs on across F' along the line where the two planes meet, so G grows
    // as a band of width sigma_p / sin(angle) along that line, far past the end of F's and
    // F''s common boundary (measured on table_scene_mug: G vertices at median depth ~26
    // layers, 32 % beyond 48, while 97 % of the steps move nothing deeper than 8 layers and
    // 99 % nothing deeper than 16). A band inside F' has F'' on both sides: the optimal cut
    // (line 15) stays near F and leaves the far band to F', but Connect, the components and
    // the cut all work on it; and a band that crosses F' splits it in two, so Connect's flood
    // runs to its bound. Bounded, the far band stays in F'' (F' keeps it, as the cut would).
    // A far part that touches no F'' (G takes the rest of F', e.g. a fragment lying on F's
    // plane) is kept whole: there the report's G moves entirely to F (line 19 with no F''),
    // at any depth. Tests: CupecSim.BoundedG... (labels of the unbounded G on the simulator's
    // scenes) and every quality test; docs/cupec.md has the figures. The depth is 5 layers
    // (CupecParams::expand_depth; 8 before): all of Alg. 2-3 (Connect's flood and BFS, the
    // components, the cut) works on G, so its cost follows |G| (table_scene_mug: |G| summed
    // over the steps 111 k at 8 layers, 73 k at 4; Alg. 2-3 instructions -21 % at 5). At 5 the
    // simulator's scenes keep the labels of the unbounded G; at 4 polyhedra's change, at 3
    // its boundary error rises from 0.0053 to 0.0087.
    // The F' neighbours of G's vertices that fail (2) are the vertices of F'' next to G:
    // Connect's seeds (line 7), listed here in the order Connect's own scan of G finds them
    // (G's vertices in order, directions lowest first; a vertex that fails (2) never joins G,
    // F's plane being fixed), s.comp holding their index; s.failed2 (a byte per vertex, read
    // more cheaply than s.comp) spares testing them again.
    std::vector<int32_t>& seeds = s.list_d;
    seeds.clear();
    s.comp.clear();
    const int depth_limit = s.params.expand_depth;
    size_t layer_end = g.size(), near_end = g.size();
    int depth = 1;
    bool bounded = false;
    for (size_t h = 0; h < g.size() && !bounded; ++h) {
      if (h == layer_end) {
        layer_end = g.size();
        if (++depth == depth_limit + 1) near_end = h;
      }
      bool touches_f2 = false;
      const int v = g[h];
      // The neighbours in F' and not in G (v is in G: an absent neighbour is none).
      const unsigned in_f1 = neighbour_mask(s, v, in_f1_not_g);
      for_each_in_mask(s, v, in_f1, [&](int u, int) {
        if (s.failed2.contains(u)) {
          touches_f2 = true;  // failed (2) before
        } else if (s.criterion2(pf, u)) {
          s.in_g.insert(u), g.push_back(u);
        } else {  // u fails (2) from every neighbour: u is in F''
          touches_f2 = true;
          s.failed2.insert(u);
          s.comp.set(u, static_cast<int32_t>(seeds.size()));
          seeds.push_back(u);
        }
      });
      bounded = depth_limit > 0 && depth > depth_limit && touches_f2;
    }
    for (int32_t u : seeds) s.failed2.erase(u);  // back at rest
    if (bounded) {  // the layers beyond depth_limit leave G (they stay in F')
      for (size_t h = near_end; h < g.size(); ++h) s.in_g.erase(g[h]);
      g.resize(near_end);
    }
    if (g.empty()) continue;
    ++st.grown;
    // Lines 6-7: F'' = F' \ G, made connected by Connect (its paths leave G).
    // (A bounded G has more of F'' next to it, its far layers: Connect finds its seeds itself.)
    if (connect_components(s, fp, g, !bounded) > 1) ++st.connected;
    size_t kept = 0;
    for (int32_t v : g)
      if (s.in_g.contains(v)) g[kept++] = v;
    g.resize(kept);
    if (g.empty()) continue;
    // Line 8: the separation plane, eqs. (4)-(5). Undefined for parallel planes.
    const Eigen::Vector3d diff = pf.n - pfp.n;
    const double norm = diff.norm();
    const bool parallel = norm < s.params.parallel_tol;
    Plane sep;
    if (!parallel) {
      sep.n = diff / norm;
      sep.d = (pf.d - pfp.d) / norm;
    }
    // Line 9: the connected components G_i of G (s.comp: vertex -> i; comp_verts holds them
    // one after another, component i at comp_start[i] .. comp_start[i+1]).
    // With each G_i, whether it is next to F and next to F'' (line 13's N), in the same pass:
    // a neighbour outside G keeps its segment while the earlier G_i are moved below.
    s.comp.clear();
    comp_verts.clear();
    std::vector<int32_t>& start = s.comp_start;
    std::vector<uint8_t>& next_to = s.comp_next_to;  // bit 0: next to F, bit 1: next to F''
    start.clear();
    next_to.clear();
    for (int32_t v0 : g) {
      if (s.comp.has(v0)) continue;
      const int32_t ci = static_cast<int32_t>(start.size());
      start.push_back(static_cast<int32_t>(comp_verts.size()));
      s.comp.set(v0, ci);
      comp_verts.push_back(v0);
      unsigned flags = 0;
      for (size_t h = start.back(); h < comp_verts.size(); ++h) {
        // Without a branch per neighbour: the neighbours in G not yet in a component, and the
        // segments of those outside G.
        const int v = comp_verts[h];
        const unsigned fresh = neighbour_mask(s, v, [&](int u) {
          const int32_t su = s.seg[u];
          const unsigned in_g = s.in_g.contains(u);  // 0 or 1: masks, not branches
          flags |= (static_cast<unsigned>(su == f) | static_cast<unsigned>(su == fp) << 1) & (in_g - 1u);
          return in_g & static_cast<unsigned>(!s.comp.has(u));
        });
        for_each_in_mask(s, v, fresh, [&](int u, int) { s.comp.set(u, ci), comp_verts.push_back(u); });
      }
      next_to.push_back(static_cast<uint8_t>(flags));
    }
    start.push_back(static_cast<int32_t>(comp_verts.size()));
    // Lines 10-18 with 19: for every G_i, its boundary B and the points N next to it outside G
    // (line 13). A G_i next to F and F'' is split by the optimal cut (line 15) and F grows into
    // it up to the cut (line 19); one next to F only has no cut in it, so F grows into all of
    // it; one not next to F at all (surrounded by F'', the report's G_2) stays with F'.
    std::vector<int32_t>& moved = s.moved;
    moved.clear();
    for (int32_t ci = 0; ci + 1 < static_cast<int32_t>(start.size()); ++ci) {
      const bool next_to_f = next_to[ci] & 1, next_to_f2 = next_to[ci] & 2;
      if (!next_to_f) continue;
      if (!next_to_f2) {
        for (int32_t h = start[ci]; h < start[ci + 1]; ++h) {
          s.seg[comp_verts[h]] = f;
          moved.push_back(comp_verts[h]);
        }
        continue;
      }
      s.comp_one.assign(comp_verts.begin() + start[ci], comp_verts.begin() + start[ci + 1]);
      const CutKind kind = cut_component(s, f, fp, ci, s.comp_one, sep, parallel, pf, pfp, moved);
      st.wave_cuts += kind == CutKind::Wave;
      st.side_cuts += kind == CutKind::SeparationSide;
      st.min_cuts += kind == CutKind::MinCut;
      st.parallel += kind == CutKind::Parallel;
    }
    // Line 20: F' <- F'' U (G \ F) is what s.seg now says. Line 21: update Q with the segments
    // adjacent to the vertices F took.
    s.size[fp] -= static_cast<int32_t>(moved.size());
    s.size[f] += static_cast<int32_t>(moved.size());
    if (!moved.empty() && !s.last_fit.empty())  // expand_again's fits of both are stale
      s.last_fit[fp].ok = s.last_fit[f].ok = false;
    st.taken += static_cast<int>(moved.size());
    for (int32_t v : moved) {
      enqueue_neighbours(v);
      // v changed segment: it and its neighbours may now border another (expand_again).
      s.interior[v] = 0;
      s.for_each_neighbour(v, [&](int u, int) { s.interior[u] = 0; });
    }
  }
  for (int32_t v : g) s.in_g.erase(v);  // back at rest
  return st;
}

ExpandStats expand_again(State& s) {
  // Why a second pass. Alg. 1 calls ExpandSegment(F_j) (line 8) right after F_j is grown, when
  // F_j's only neighbours are the segments created before it. A segment F_k created later,
  // from points F_j's plane did not take, meets F_j only in F_k's own ExpandSegment, with F_k's
  // plane — often the less reliable one: the late segments are the small leftovers along
  // boundaries, whose plane is fitted to a few points next to an edge. So a boundary between
  // a large early segment and a late fragment is never cut with the large segment's plane, and
  // fragments that lie on it (within sigma_p, criterion (2)) stay separate and are dropped
  // below min_size. Running Alg. 2 once more for every segment, now that all its neighbours
  // exist, cuts every boundary with the planes of both sides. Measured (docs/cupec.md, scan
  // seeds 1-3 x method seeds 1-2, SegComp T = 0.8): boundary error with ExpandSegment on
  // office 0.0147 -> 0.0111 (plain growth 0.0301), polyhedra 0.0155 -> 0.0066 (0.0421).
  ExpandStats total;
  const size_t ids = s.planes.size();
  s.last_fit.assign(ids, PlaneFit{});
  // The segments' vertices, bucketed by segment id at the start of the pass. Until its turn a
  // segment only loses vertices (to the earlier ones expanding), so its bucket less those
  // lost is its point set when its turn comes; expand_segment appends what it then takes.
  std::vector<int32_t>& start = s.count;
  std::vector<int32_t>& by_segment = s.sorted;
  start.assign(ids + 1, 0);
  // interior[v]: every mesh neighbour of v is in v's segment. Such a vertex adds nothing to
  // Q; expand_segment clears the flag around every vertex that changes segment, so a vertex
  // still flagged at its segment's turn has no neighbour elsewhere and is left out of the
  // frontier passed to expand_segment (the same Q, the same per-segment lists, in order).
  // (interior[v] of an unassigned vertex is never read: no vertex enters F from A here.)
  const int32_t* seg = s.seg.data();
  for (size_t v = 0; v < s.n; ++v)
    if (seg[v] > 0) ++start[seg[v] + 1];
  auto interior_checked = [&](size_t v) {
    const int32_t sv = seg[v];
    const unsigned m = s.nbr[v];
    int32_t other = 0;  // an absent neighbour reads v itself
    for (int k = 0; k < 6; ++k)
      other |= seg[static_cast<ptrdiff_t>(v) + (s.delta[k] & -static_cast<int>(m >> k & 1u))] ^ sv;
    s.interior[v] = sv > 0 && other == 0;
  };
  const int rows = s.rows, cols = s.cols;
  for (int r = 0; r < rows; ++r) {
    const size_t row = static_cast<size_t>(r) * cols;
    if (r == 0 || r + 1 >= rows || cols < 3) {
      for (int c = 0; c < cols; ++c) interior_checked(row + c);
      continue;
    }
    interior_checked(row);
    // Inside the grid: the same test without index arithmetic per direction, branch-free
    // (neighbour k of kNeighbourOffsets at (0,+1), (1,+1), (1,0), (0,-1), (-1,-1), (-1,0)).
    const int32_t *mid = seg + row, *up = mid - cols, *down = mid + cols;
    const uint8_t* nb = s.nbr.data() + row;
    uint8_t* __restrict out = s.interior.data() + row;
    for (int c = 1; c + 1 < cols; ++c) {
      const int32_t sv = mid[c];
      const int32_t m = nb[c];
      auto bit = [m](int k) { return -((m >> k) & 1); };  // all ones when neighbour k exists
      const int32_t other = ((mid[c + 1] ^ sv) & bit(0)) | ((down[c + 1] ^ sv) & bit(1)) |
                            ((down[c] ^ sv) & bit(2)) | ((mid[c - 1] ^ sv) & bit(3)) |
                            ((up[c - 1] ^ sv) & bit(4)) | ((up[c] ^ sv) & bit(5));
      out[c] = static_cast<uint8_t>((sv > 0) & (other == 0));
    }
    interior_checked(row + cols - 1);
  }
  for (size_t id = 1; id < ids; ++id) start[id + 1] += start[id];
  by_segment.resize(static_cast<size_t>(start[ids]));
  std::vector<int32_t>& fill = s.dense;
  fill.assign(start.begin(), start.end());
  for (size_t v = 0; v < s.n; ++v)
    if (s.seg[v] > 0) by_segment[fill[s.seg[v]]++] = static_cast<int32_t>(v);
  std::vector<int32_t>& members = s.list_a;
  std::vector<int32_t>& frontier = s.list_f;
  for (size_t id = 1; id < ids; ++id) {
    const int32_t f = static_cast<int32_t>(id);
    if (s.size[f] < s.params.expand_min_size) continue;
    members.clear();
    frontier.clear();
    for (int32_t h = start[id]; h < start[id + 1]; ++h) {
      const int32_t v = by_segment[h];
      if (s.seg[v] != f) continue;
      members.push_back(v);
      if (!s.interior[v]) frontier.push_back(v);
    }
    // F's plane for this pass: the least-squares plane of its points now (the first pass and
    // the earlier segments' turns have moved points since it was fitted after growth).
    if (members.size() >= 3) {
      const PlaneFit fit = s.fit(members);
      if (fit.ok) s.planes[f] = fit.plane;
      s.last_fit[f] = fit;
    }
    const ExpandStats st = expand_segment(s, f, frontier);
    total.neighbours += st.neighbours;
    total.grown += st.grown;
    total.connected += st.connected;
    total.wave_cuts += st.wave_cuts;
    total.side_cuts += st.side_cuts;
    total.min_cuts += st.min_cuts;
    total.parallel += st.parallel;
    total.taken += st.taken;
  }
  return total;
}

}  // namespace dualmap::cupec
