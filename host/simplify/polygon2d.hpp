#pragma once
// 2D polygon helpers for the polygon simplification mode: Douglas-Peucker on closed loops,
// an edge-crossing test, hole bridging and ear clipping. Points are in a segment's plane
// coordinates (metres); `id` carries each vertex's grid index through to the output.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace dualmap::simplify_detail {

struct LoopVertex {
  Eigen::Vector2d p;
  size_t id;
  bool pinned = false;  ///< simplify_loop keeps it (a vertex shared with a seam triangle)
};
using Loop = std::vector<LoopVertex>;

/// Twice the signed area (positive = counter-clockwise).
double signed_area2(const Loop& loop);

/// Douglas-Peucker on a closed loop: keeps vertex 0, the vertex farthest from it and every
/// pinned vertex, and every vertex farther than tol from the chord of the kept ones around it
/// (each chain between consecutive kept vertices is simplified on its own). Never returns fewer than
/// 3 vertices for a loop of 3 or more unless every vertex is within tol of one chord (then 2).
Loop simplify_loop(const Loop& loop, double tol);

/// True when two edges of the loops cross (or overlap) other than at a shared vertex id.
bool loops_cross(const std::vector<const Loop*>& loops);

/// Ear-clips the counter-clockwise `outer` with clockwise `holes` (holes are bridged to the
/// outer ring first, rightmost hole first). Appends triangles as triples of vertex ids.
void triangulate(const Loop& outer, const std::vector<Loop>& holes, std::vector<size_t>& tris);

}  // namespace dualmap::simplify_detail
