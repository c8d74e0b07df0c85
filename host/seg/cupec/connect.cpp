#include "host/seg/cupec/connect.hpp"
#include "host/seg/cupec/neighbours.hpp"

#include <algorithm>
#include <bit>
#include <tuple>

namespace dualmap::cupec {
namespace {

int32_t find_root(std::vector<int32_t>& uf, int32_t a) {
  while (uf[a] != a) {
    uf[a] = uf[uf[a]];
    a = uf[a];
  }
  return a;
}

/// Connect's BFS labels (owner component, distance, parent) in a StampMap<State::Reach>.
struct WideReach {
  StampMap<State::Reach>& m;
  void clear() { m.clear(); }
  /// Reads u's entry into (comp, dist); false when u is unreached.
  bool get(int u, int32_t& comp, int32_t& dist) const {
    const State::Reach r = m.get(u, State::Reach{-1, 0, -1});
    comp = r.comp, dist = r.dist;
    return r.comp >= 0;
  }
  int32_t comp(int u) const { return m.get(u, State::Reach{-1, 0, -1}).comp; }
  /// u reached from u - delta[k] (k < 0: a seed), at distance dist.
  void set(int u, int32_t comp, int32_t dist, int k, int from) { m.set(u, {comp, dist, k < 0 ? -1 : from}); }
  int32_t parent(int u) const { return m.get(u, State::Reach{-1, 0, -1}).parent; }
};

/// The same labels packed into one uint32 per vertex: comp << (dist_bits + 3) | dist << 3 |
/// direction k of the step that reached it (7: a seed). Exact while dist < 2^dist_bits and
/// comp < 2^(29 - dist_bits) (the caller checks both bounds).
struct PackedReach {
  StampMap<uint32_t>& m;
  const int* delta;
  int dist_bits;
  void clear() { m.clear(); }
  bool get(int u, int32_t& comp, int32_t& dist) const {
    if (!m.has(u)) return false;
    const uint32_t x = m.get(u, 0);
    comp = static_cast<int32_t>(x >> (dist_bits + 3));
    dist = static_cast<int32_t>((x >> 3) & ((1u << dist_bits) - 1));
    return true;
  }
  int32_t comp(int u) const { return static_cast<int32_t>(m.get(u, 0) >> (dist_bits + 3)); }
  void set(int u, int32_t comp, int32_t dist, int k, int) {
    m.set(u, static_cast<uint32_t>(comp) << (dist_bits + 3) | static_cast<uint32_t>(dist) << 3 |
                 static_cast<uint32_t>(k < 0 ? 7 : k));
  }
  int32_t parent(int u) const {
    const unsigned k = m.get(u, 7) & 7u;
    return k == 7 ? -1 : u - delta[k];
  }
};

/// Alg. 3 lines 3-7 (see connect_components): BFS through G from the seeds, candidate links,
/// Kruskal, and the tree paths moved from G to F''. Returns k_count.
template <class ReachLabels>
int link_components(State& s, const std::vector<int32_t>& seeds,
                    const std::vector<int32_t>& seed_comp, int k_count, ReachLabels& reach) {
  std::vector<int32_t>& q = s.queue;
  std::vector<int32_t>& uf = s.uf;
  reach.clear();
  q.clear();
  for (size_t i = 0; i < seeds.size(); ++i) {
    reach.set(seeds[i], seed_comp[i], 0, -1, -1);
    q.push_back(seeds[i]);
  }
  s.links.clear();
  for (size_t head = 0; head < q.size(); ++head) {
    const int v = q[head];
    int32_t cv = -1, dv = 0;
    reach.get(v, cv, dv);
    for_each_neighbour_of(s, v, [&](int u, int k) {
      int32_t cu, du;
      if (reach.get(u, cu, du)) {
        if (cu != cv && v < u) s.links.push_back({dv + 1 + du, v, u});
        return;
      }
      if (!s.in_g.contains(u)) return;  // paths run through G only
      reach.set(u, cv, dv + 1, k, v);
      q.push_back(u);
    });
  }
  std::sort(s.links.begin(), s.links.end(), [](const State::Link& x, const State::Link& y) {
    return std::tie(x.length, x.a, x.b) < std::tie(y.length, y.a, y.b);
  });
  uf.resize(static_cast<size_t>(k_count));
  for (int i = 0; i < k_count; ++i) uf[i] = i;
  int joined = 0;
  for (const State::Link& e : s.links) {
    const int32_t ra = find_root(uf, reach.comp(e.a)), rb = find_root(uf, reach.comp(e.b));
    if (ra == rb) continue;
    uf[ra] = rb;
    // Alg. 3 lines 5-7: add the path of this tree edge to F'' (its G vertices leave G).
    for (int32_t end : {e.a, e.b})
      for (int32_t v = end; v >= 0; v = reach.parent(v)) s.in_g.erase(v);
    if (++joined == k_count - 1) break;
  }
  return k_count;
}

}  // namespace

int connect_components(State& s, int32_t fp, const std::vector<int32_t>& g, bool seeds_known) {
  auto in_f2 = [&](int u) { return s.seg[u] == fp && !s.in_g.contains(u); };
  // Seeds: the vertices of F'' adjacent to G. Every split of F' \ G happens along G, so each
  // component of F'' created by removing G contains a seed.
  std::vector<int32_t>& seeds = s.list_d;
  if (!seeds_known) {
    seeds.clear();
    s.comp.clear();  // comp: vertex -> index of the seed whose wave reached it first
    for (int32_t v : g)
      for_each_neighbour_of(s, v, [&](int u, int) {
        if (in_f2(u) && !s.comp.has(u)) {
          s.comp.set(u, static_cast<int32_t>(seeds.size()));
          seeds.push_back(u);
        }
      });
  }
  if (seeds.size() <= 1) return static_cast<int>(seeds.size());

  // Alg. 3 line 2: components of F''. One breadth-first wave from all seeds at once over F'';
  // waves that meet are united (union-find). A wave that runs out of vertices is a whole
  // component; once at most one wave is still running, the rest is one component, so the
  // flood stops early instead of visiting all of a large F''. The flood is also bounded to
  // 8 |G| + 256 visits: the waves still running then are taken as one component. Measured on
  // table_scene_mug, without the bound the waves of the one large component of a big F' (the
  // table) take ~30 |G| visits to meet around the islands of F'' inside G, while every island
  // (a pocket of F' points off F's plane, surrounded by G) finishes within a few |G|. The
  // bound errs only when G cuts F' into two large parts; the cut then falls back to the
  // separation plane's side (wave_cut.cpp), which is the same cut when G lies across F'.
  std::vector<int32_t>& uf = s.uf;
  std::vector<int32_t>& pending = s.uf_count;  // queued, unprocessed vertices per root
  uf.resize(seeds.size());
  pending.assign(seeds.size(), 1);
  for (size_t i = 0; i < seeds.size(); ++i) uf[i] = static_cast<int32_t>(i);
  int running = static_cast<int>(seeds.size());
  std::vector<int32_t>& q = s.queue;
  q.assign(seeds.begin(), seeds.end());
  const size_t budget = 8 * g.size() + 256;
  for (size_t head = 0; head < q.size() && running > 1 && head < budget; ++head) {
    const int v = q[head];
    const int32_t label_v = s.comp.get(v, 0);
    int32_t rv = find_root(uf, label_v);
    for_each_neighbour_of(s, v, [&](int u, int) {
      // A labelled vertex is a seed or was queued: in F'' (the F'' test only for the others).
      const int32_t label_u = s.comp.get(u, -1);
      if (label_u < 0) {
        if (!in_f2(u)) return;
        s.comp.set(u, rv);
        ++pending[rv];
        q.push_back(u);
        return;
      }
      if (label_u == label_v || label_u == rv) return;  // same wave, no find needed
      const int32_t ru = find_root(uf, label_u);
      if (ru == rv) return;
      // Two waves meet: one component. Both were running (a finished wave has no vertex left
      // to meet with); the union runs on as one.
      uf[ru] = rv;
      pending[rv] += pending[ru];
      --running;
    });
    if (--pending[rv] == 0) --running;  // this wave ran out: a complete component
  }
  // Component index of every seed (dense 0..K-1).
  std::vector<int32_t>& seed_comp = s.list_e;
  seed_comp.assign(seeds.size(), -1);
  int k_count = 0;
  int32_t running_root = -1;  // all waves still running (bound reached) join one component
  for (size_t i = 0; i < seeds.size(); ++i) {
    int32_t r = find_root(uf, static_cast<int32_t>(i));
    if (pending[r] > 0) {
      if (running_root < 0) running_root = r;
      r = running_root;
    }
    if (seed_comp[r] < 0) seed_comp[r] = k_count++;
    seed_comp[i] = seed_comp[r];
  }
  if (k_count <= 1) return k_count;

  // Alg. 3 line 3: the graph of components with shortest-path costs. A multi-source BFS through
  // G from every seed (owner = its component) labels G by nearest component; each mesh edge
  // whose ends have different owners is a candidate link of length dist(a) + 1 + dist(b).
  // These links contain a minimum spanning tree of the complete shortest-path graph (the
  // Voronoi-dual argument of Mehlhorn's Steiner-tree approximation), so Kruskal on them gives
  // Alg. 3 line 4.
  if (const int dist_bits = std::bit_width(g.size()); k_count <= (1 << (29 - dist_bits))) {
    // Owner, distance (<= |G|) and parent direction fit one 32-bit value: 8-byte map entries.
    PackedReach reach{s.reach_packed, s.delta, dist_bits};
    return link_components(s, seeds, seed_comp, k_count, reach);
  }
  WideReach reach{s.reach};
  return link_components(s, seeds, seed_comp, k_count, reach);
}

}  // namespace dualmap::cupec
