#pragma once
// Alg. 2 lines 12-19 of ARP3D.TR3 (the boundary B of a component G_i, the optimal cut by wave
// propagation, F grown into G_i up to the cut) read, for every vertex they visit, its role
// (F, F'', G_i, other), its side of the separation plane, its mesh edges and which of its
// wedges are triangles of the region H around G_i. Looked up in the per-scan arrays (s.seg,
// s.in_g, s.comp, s.xyz, s.nbr, s.wedges, ...) these reads are spread over the whole scan; the
// CutIndex copies them once per component into compact arrays with local ids, and the cut
// runs on those (wave_cut.cpp). Serial host code, like the rest of the cut search.
#include <array>
#include <cstdint>
#include <vector>

namespace dualmap {
struct Plane;
}

namespace dualmap::cupec {

struct State;

/// F, F'' = F' \ G, G_i itself, or anything else (CutRoles::role, cut_roles.hpp).
enum CutRole : uint8_t { kF, kF2, kGi, kOther };

/// G_i and every grid neighbour of its vertices (in the six directions of kNeighbourOffsets),
/// with local ids 0..size()-1. Local ids [0, touched_end) are G_i and its mesh neighbours in
/// the order cut_component lists them (G_i's vertices in order, each followed by its mesh
/// neighbours not listed yet, lowest direction first); the other grid neighbours follow.
/// Every grid triangle with a corner in G_i has all three corners in the index (they are grid
/// neighbours of that corner), which is what lets the wave run on local ids.
struct CutIndex {
  /// A grid neighbour outside the grid or not in the index.
  static constexpr int32_t kNone = -1;
  /// code[]: role (CutRole, bits 0-1) | side of the separation plane << 2;
  /// kOutsideCode (role kOther) for a vertex not in the index.
  static constexpr uint8_t kOutsideCode = 3;
  /// bounds[] bits: which triangles across the cell at the vertex lie outside the grid.
  static constexpr uint8_t kFirstRow = 1, kFirstColumn = 2, kLastCellRow = 4, kLastCellColumn = 8;

  int32_t count = 0;                             ///< vertices in the index (local ids 0..count-1)
  // Per local id (entries from count on are stale):
  std::vector<int32_t> vertex;                   ///< local id -> vertex of the scan
  std::vector<std::array<int32_t, 6>> grid;      ///< local ids of the six grid neighbours, or kNone
  std::vector<uint8_t> code;                     ///< role | side << 2
  std::vector<uint8_t> mesh;                     ///< s.nbr of the vertex: bit k = mesh edge k
  std::vector<uint8_t> region;                   ///< bit k = wedge k is a triangle of H
  std::vector<uint8_t> bounds;                   ///< kFirstRow | ... of the vertex's cell
  std::vector<int32_t> gi;                       ///< local ids of G_i, in the caller's order
  int32_t touched_end = 0;                       ///< G_i and its mesh neighbours: [0, touched_end)
  /// Scratch of the cut running on this index (local ids): he_seen and visited sized and
  /// zeroed by build_cut_index, cut, tri_dist and tri_parent by the wave (wave_cut.cpp).
  std::vector<uint8_t> he_seen, cut, visited;
  std::vector<int32_t> tri_dist, tri_parent, queue;
  std::vector<int32_t> sources, level, arc, path;  ///< min_cut_indexed's
  std::vector<int8_t> flow;                         ///< min_cut_indexed: per 6 l + k
  /// vertex -> local id, kNone at rest (between cuts); sized to the scan on first use.
  std::vector<int32_t> local_of;

  int32_t size() const { return count; }
  /// Code of local id l, kOutsideCode for kNone.
  uint8_t code_of(int32_t l) const { return l < 0 ? kOutsideCode : code[l]; }
  /// Role of local id l (kOther for kNone).
  CutRole role_of(int32_t l) const { return static_cast<CutRole>(code_of(l) & 3u); }
  /// Cut cost of the edge between local ids a and b (CutRoles::cost): 0 when the separation
  /// plane separates them, else 1.
  int cost(int32_t a, int32_t b) const { return ((code_of(a) ^ code_of(b)) & 4u) ? 0 : 1; }
  /// Local id of the cell vertex of wedge k (0..5) of local vertex l (the triangle is
  /// 2 * cell + lower, lower = k & 1): l itself for k = 0, 1; its (0,-1) neighbour for 2;
  /// (-1,-1) for 3, 4; (-1,0) for 5.
  int32_t wedge_cell(int32_t l, int k) const {
    return k < 2 ? l : grid[l][k == 2 ? 3 : k < 5 ? 4 : 5];
  }
  /// Local triangle id (2 * local cell + lower) of wedge k of local vertex l.
  int32_t wedge(int32_t l, int k) const { return 2 * wedge_cell(l, k) + (k & 1); }
};

/// Fills s.cut_local for component `ci` of G (`gi`: its vertices; roles from s.seg, s.in_g and
/// s.comp as CutRoles::role gives them for F = segment f, F' = segment fp; sides from
/// `sep` as CutRoles::side) and the region masks of H (`region`).
/// s.cut_local.local_of holds the local ids until release_cut_index.
void build_cut_index(State& s, int32_t f, int32_t fp, int32_t ci, const std::vector<int32_t>& gi,
                     const Plane& sep);

/// Puts s.cut_local.local_of back at rest (kNone for the index's vertices).
void release_cut_index(State& s);

}  // namespace dualmap::cupec
