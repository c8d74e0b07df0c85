#include "host/seg/cupec/local_index.hpp"


#include "host/seg/cupec/cut_roles.hpp"
#include "host/seg/cupec/state.hpp"

namespace dualmap::cupec {

namespace {

/// Bit k set when the grid neighbour of (r, c) in direction k of kNeighbourOffsets ((0,+1),
/// (1,+1), (1,0), (0,-1), (-1,-1), (-1,0)) lies inside a rows x cols grid.
unsigned in_grid_mask(int r, int c, int rows, int cols) {
  unsigned m = 63;
  if (c + 1 >= cols) m &= ~3u;
  if (r + 1 >= rows) m &= ~6u;
  if (c == 0) m &= ~24u;
  if (r == 0) m &= ~48u;
  return m;
}

}  // namespace

void build_cut_index(State& s, int32_t f, int32_t fp, int32_t ci, const std::vector<int32_t>& gi,
                     const Plane& sep) {
  CutIndex& x = s.cut_local;
  if (x.local_of.size() != s.n) x.local_of.assign(s.n, CutIndex::kNone);
  // At most G_i and six neighbours of each of its vertices (the lists only grow: x.count).
  const size_t cap = 7 * gi.size();
  if (x.vertex.size() < cap) {
    x.vertex.resize(cap);
    x.code.resize(cap);
    x.grid.resize(cap);
    x.bounds.resize(cap);
    x.mesh.resize(cap);
  }
  x.gi.resize(gi.size());
  int32_t* const local_of = x.local_of.data();
  int32_t* const vertex = x.vertex.data();
  uint8_t* const code = x.code.data();
  int32_t m = 0;
  const CutRoles roles{s, f, fp, ci, sep};
  auto side = [&](int v) { return roles.side(v) ? 4u : 0u; };
  auto add = [&](int v) {
    int32_t l = local_of[v];
    if (l >= 0) return l;
    l = m++;
    local_of[v] = l;
    vertex[l] = v;
    code[l] = static_cast<uint8_t>(roles.role(v) | side(v));
    return l;
  };
  const int rows = s.rows, cols = s.cols;
  auto bounds_of = [&](int r, int c) {
    return static_cast<uint8_t>((r == 0 ? CutIndex::kFirstRow : 0) | (c == 0 ? CutIndex::kFirstColumn : 0) |
                                (r >= rows - 2 ? CutIndex::kLastCellRow : 0) |
                                (c >= cols - 2 ? CutIndex::kLastCellColumn : 0));
  };
  // Local ids [0, touched_end): G_i and its mesh neighbours in cut_component's order (the
  // boundary cycles of Alg. 2 line 12 are traced in it), with G_i's local adjacency. A vertex
  // of G_i is kGi. Its other grid neighbours (corners of grid triangles at G_i that are no
  // mesh triangles: the wave tests their roles too) follow, in the same order.
  std::vector<int32_t>& deferred = x.queue;  // l * 8 + k of the grid-only neighbours
  deferred.clear();
  for (size_t j = 0; j < gi.size(); ++j) {
    const int g = gi[j];
    int32_t l = local_of[g];
    if (l < 0) {
      l = m++;
      local_of[g] = l;
      vertex[l] = g;
      code[l] = static_cast<uint8_t>(kGi | side(g));
    }
    x.gi[j] = l;
    const int r = g / cols, c = g - r * cols;
    const unsigned in = in_grid_mask(r, c, rows, cols), mesh = s.nbr[g];
    x.mesh[l] = static_cast<uint8_t>(mesh);
    x.bounds[l] = bounds_of(r, c);
    for (int k = 0; k < 6; ++k) {  // lowest direction first, as State::for_each_neighbour
      int32_t to = CutIndex::kNone;
      if (mesh >> k & 1) to = add(g + s.delta[k]);
      else if (in >> k & 1) deferred.push_back(l * 8 + k);
      x.grid[l][k] = to;
    }
  }
  x.touched_end = m;
  for (int32_t d : deferred) x.grid[d >> 3][d & 7] = add(vertex[d >> 3] + s.delta[d & 7]);
  // The adjacency of every other vertex in the index (its neighbours outside it stay kNone).
  for (int32_t l = 0; l < m; ++l) {
    if ((code[l] & 3u) == kGi) continue;  // done above
    const int v = vertex[l];
    const int r = v / cols, c = v - r * cols;
    const unsigned in = in_grid_mask(r, c, rows, cols);
    for (int k = 0; k < 6; ++k) x.grid[l][k] = (in >> k & 1) ? local_of[v + s.delta[k]] : CutIndex::kNone;
    x.mesh[l] = s.nbr[v];
    x.bounds[l] = bounds_of(r, c);
  }
  x.count = m;
  // Region H: mesh triangles with no corner of role kOther and a corner in G_i. Each is
  // wedge k of a G_i vertex g, (g, a = neighbour k, b = neighbour k+1), and wedge k+2 of a and
  // k+4 of b (mod 6: the directions go round a hexagon).
  x.region.assign(static_cast<size_t>(m), 0);
  static constexpr uint8_t kBit[10] = {1, 2, 4, 8, 16, 32, 1, 2, 4, 8};  // 1 << (k mod 6)
  for (int32_t lg : x.gi) {
    const std::array<int32_t, 6>& n = x.grid[lg];
    unsigned ok = 0;  // bit k: neighbour k is in the index and not kOther
    for (int k = 0; k < 6; ++k) ok |= (n[k] >= 0 && (code[n[k]] & 3u) != kOther ? 1u : 0u) << k;
    const unsigned w = s.wedges[vertex[lg]] & ok & (ok >> 1 | ok << 5) & 63u;
    x.region[lg] |= static_cast<uint8_t>(w);
    for (unsigned b = w; b != 0; b &= b - 1) {
      const int k = __builtin_ctz(b);
      x.region[n[k]] |= kBit[k + 2];
      x.region[n[k == 5 ? 0 : k + 1]] |= kBit[k + 4];
    }
  }
  x.he_seen.assign(static_cast<size_t>(m), 0);
  x.visited.assign(static_cast<size_t>(m), 0);
}

void release_cut_index(State& s) {
  CutIndex& x = s.cut_local;
  for (int32_t l = 0; l < x.count; ++l) x.local_of[x.vertex[l]] = CutIndex::kNone;
  x.count = 0;
}

}  // namespace dualmap::cupec
