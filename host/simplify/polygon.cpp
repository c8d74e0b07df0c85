// Stage 7, mode "polygon": each segment's boundary loops, simplified within sigma_p in the
// plane and ear-clipped, so a wall of any size becomes a handful of triangles.
#include <tbb/enumerable_thread_specific.h>

#include <Eigen/Geometry>
#include <array>
#include <algorithm>
#include <cmath>

#include "host/seg/przybylski/tasks.hpp"
#include "host/simplify/mesh_builder.hpp"
#include "host/simplify/polygon2d.hpp"
#include "host/simplify/simplify.hpp"

namespace dualmap::simplify_detail {
namespace {

/// A boundary half-edge of a segment's triangle set, in grid index space (x = col, y = row;
/// every grid triangle is counter-clockwise there, the segment on the edge's left).
struct HalfEdge {
  uint32_t from, to;
  int32_t segment;
  float inside_x, inside_y;  ///< centroid of the segment triangle it bounds (index space)
};

std::vector<HalfEdge> boundary_edges(const Mesh& mesh, const std::vector<int32_t>& label) {
  const size_t cols = static_cast<size_t>(mesh.cols);
  std::vector<HalfEdge> edges;
  auto in = [&](long r, long c, uint8_t t, int32_t k) {
    if (r < 0 || c < 0 || r + 1 >= mesh.rows || c + 1 >= mesh.cols) return false;
    return triangle_in_segment(mesh, label, static_cast<size_t>(r) * cols + c, t, k);
  };
  for (long r = 0; r + 1 < mesh.rows; ++r)
    for (long c = 0; c + 1 < mesh.cols; ++c) {
      const size_t a = static_cast<size_t>(r) * cols + c;
      const int32_t k = label[a];
      const uint32_t v00 = static_cast<uint32_t>(a), v01 = v00 + 1,
                     v10 = static_cast<uint32_t>(a + cols), v11 = v10 + 1;
      const float x = static_cast<float>(c), y = static_cast<float>(r);
      if (in(r, c, kTriUpper, k)) {  // (r,c) -> (r,c+1) -> (r+1,c+1)
        const float ix = x + 2.0f / 3, iy = y + 1.0f / 3;
        if (!in(r - 1, c, kTriLower, k)) edges.push_back({v00, v01, k, ix, iy});
        if (!in(r, c + 1, kTriLower, k)) edges.push_back({v01, v11, k, ix, iy});
        if (!in(r, c, kTriLower, k)) edges.push_back({v11, v00, k, ix, iy});
      }
      if (in(r, c, kTriLower, k)) {  // (r,c) -> (r+1,c+1) -> (r+1,c)
        const float ix = x + 1.0f / 3, iy = y + 2.0f / 3;
        if (!in(r, c, kTriUpper, k)) edges.push_back({v00, v11, k, ix, iy});
        if (!in(r + 1, c, kTriUpper, k)) edges.push_back({v11, v10, k, ix, iy});
        if (!in(r, c - 1, kTriUpper, k)) edges.push_back({v10, v00, k, ix, iy});
      }
    }
  return edges;
}

struct IndexLoop {
  std::vector<uint32_t> v;
  double area2 = 0;        ///< index space, > 0 outer, < 0 hole
  float inside_x = 0, inside_y = 0;
};

/// Links one segment's boundary half-edges into closed loops. At a vertex with several
/// outgoing edges (two parts of the segment touching at a corner) the loop takes the first
/// edge clockwise from the way back, so loops touching at a point stay separate and simple.
std::vector<IndexLoop> trace_loops(const HalfEdge* e, size_t count, int cols,
                                   std::vector<int32_t>& first_out) {
  std::vector<int32_t> next_out(count, -1);
  for (size_t i = 0; i < count; ++i) {
    next_out[i] = first_out[e[i].from];
    first_out[e[i].from] = static_cast<int32_t>(i);
  }
  auto xy = [&](uint32_t v) {
    return Eigen::Vector2d(static_cast<double>(v % cols), static_cast<double>(v / cols));
  };
  std::vector<char> used(count, 0);
  std::vector<IndexLoop> loops;
  for (size_t start = 0; start < count; ++start) {
    if (used[start]) continue;
    IndexLoop loop;
    loop.inside_x = e[start].inside_x;
    loop.inside_y = e[start].inside_y;
    size_t cur = start;
    used[cur] = 1;
    for (size_t guard = 0; guard <= count; ++guard) {
      loop.v.push_back(e[cur].from);
      const uint32_t at = e[cur].to;
      const Eigen::Vector2d back = xy(e[cur].from) - xy(at);
      int32_t best = -1;
      double best_turn = 1e9;
      for (int32_t o = first_out[at]; o >= 0; o = next_out[o]) {
        if (used[o] && static_cast<size_t>(o) != start) continue;
        const Eigen::Vector2d out = xy(e[o].to) - xy(at);
        double turn = -std::atan2(back.x() * out.y() - back.y() * out.x(), back.dot(out));
        if (turn <= 0) turn += 2 * M_PI;  // clockwise angle from `back`, in (0, 2 pi]
        if (turn < best_turn) {
          best_turn = turn;
          best = o;
        }
      }
      if (best < 0 || static_cast<size_t>(best) == start) break;
      cur = static_cast<size_t>(best);
      used[cur] = 1;
    }
    for (size_t i = 0, n = loop.v.size(); i < n; ++i) {
      const Eigen::Vector2d p = xy(loop.v[i]), q = xy(loop.v[(i + 1) % n]);
      loop.area2 += p.x() * q.y() - q.x() * p.y();
    }
    loops.push_back(std::move(loop));
  }
  for (size_t i = 0; i < count; ++i) first_out[e[i].from] = -1;  // leave it clean for reuse
  return loops;
}

/// Point-in-polygon (even-odd) in index space.
bool contains(const IndexLoop& loop, int cols, double x, double y) {
  bool in = false;
  for (size_t i = 0, n = loop.v.size(), j = n - 1; i < n; j = i++) {
    const double xi = loop.v[i] % cols, yi = loop.v[i] / cols;
    const double xj = loop.v[j] % cols, yj = loop.v[j] / cols;
    if ((yi > y) != (yj > y) && x < (xj - xi) * (y - yi) / (yj - yi) + xi) in = !in;
  }
  return in;
}

/// Grid-vertex triangles of one segment k from its boundary half-edges e[0..count).
/// Vertices with pinned[g] set (those of seam triangles) are kept by the simplification, so
/// the seams share them with the planar triangles.
void segment_triangles(const Mesh& mesh, const Segmentation& seg, const std::vector<float>& xyz,
                       const SimplifyParams& params, const std::vector<char>& pinned,
                       const HalfEdge* e, size_t count, std::vector<int32_t>& first_out,
                       std::vector<size_t>& tris) {
  const int32_t k = e[0].segment;
  const std::vector<IndexLoop> loops = trace_loops(e, count, mesh.cols, first_out);
  // Plane coordinates (u, v), oriented so that the largest outer loop runs counter-clockwise.
  const Eigen::Vector3d n = seg.planes[k - 1].n;
  Eigen::Vector3d u = n.unitOrthogonal();
  auto to_loop = [&](const IndexLoop& il, const Eigen::Vector3d& uu) {
    const Eigen::Vector3d vv = n.cross(uu);
    Loop l;
    l.reserve(il.v.size());
    for (uint32_t g : il.v) {
      const Eigen::Vector3d p(xyz[3 * g], xyz[3 * g + 1], xyz[3 * g + 2]);
      l.push_back({Eigen::Vector2d(p.dot(uu), p.dot(vv)), g, pinned[g] != 0});
    }
    return l;
  };
  int largest = -1, outers = 0;
  for (size_t i = 0; i < loops.size(); ++i)
    if (loops[i].area2 > 0) {
      ++outers;
      if (largest < 0 || loops[i].area2 > loops[largest].area2) largest = static_cast<int>(i);
    }
  if (largest < 0) return;
  if (signed_area2(to_loop(loops[largest], u)) < 0) u = -u;
  // Each hole goes with the smallest outer loop around it (with one outer loop: that one;
  // else the outer loops' bounding boxes filter before the even-odd test).
  std::vector<std::vector<size_t>> holes_of(loops.size());
  std::vector<std::array<double, 4>> box(loops.size());
  for (size_t o = 0; o < loops.size(); ++o) {
    box[o] = {INFINITY, INFINITY, -INFINITY, -INFINITY};
    for (uint32_t g : loops[o].v) {
      const double x = g % mesh.cols, y = g / mesh.cols;
      box[o] = {std::min(box[o][0], x), std::min(box[o][1], y), std::max(box[o][2], x),
                std::max(box[o][3], y)};
    }
  }
  for (size_t h = 0; h < loops.size(); ++h) {
    if (loops[h].area2 >= 0) continue;
    const double hx = loops[h].inside_x, hy = loops[h].inside_y;
    int best = -1;
    if (outers == 1) {
      best = largest;  // the segment's triangles lie inside its one outer loop, holes too
    } else {
      for (size_t o = 0; o < loops.size(); ++o)
        if (loops[o].area2 > 0 && hx >= box[o][0] && hx <= box[o][2] && hy >= box[o][1] &&
            hy <= box[o][3] && (best < 0 || loops[o].area2 < loops[best].area2) &&
            contains(loops[o], mesh.cols, hx, hy))
          best = static_cast<int>(o);
    }
    if (best >= 0) holes_of[best].push_back(h);
  }
  for (size_t o = 0; o < loops.size(); ++o) {
    if (loops[o].area2 <= 0) continue;
    const Loop outer_full = to_loop(loops[o], u);
    std::vector<Loop> holes_full;
    for (size_t h : holes_of[o]) holes_full.push_back(to_loop(loops[h], u));
    // Simplify within sigma_p; halve the tolerance while simplified loops cross or the outer
    // loop lost half its area.
    Loop outer;
    std::vector<Loop> holes;
    for (double tol = params.sigma_p;; tol *= 0.5) {
      if (tol < 1e-4) tol = 0;
      outer = simplify_loop(outer_full, tol);
      if (outer.size() < 3) outer = outer_full;
      holes.clear();
      for (const Loop& h : holes_full) {
        Loop s = simplify_loop(h, tol);
        if (s.size() >= 3) holes.push_back(std::move(s));
      }
      std::vector<const Loop*> all{&outer};
      for (const Loop& h : holes) all.push_back(&h);
      // A loop simplified to a sliver (a strip narrower than sigma_p) would triangulate into
      // flat triangles only: also a reason to halve.
      const bool sliver =
          std::fabs(signed_area2(outer)) < 0.5 * std::fabs(signed_area2(outer_full));
      if (tol == 0 || (!sliver && !loops_cross(all))) break;
    }
    for (Loop& h : holes)
      if (signed_area2(h) > 0) std::reverse(h.begin(), h.end());
    if (signed_area2(outer) < 0) std::reverse(outer.begin(), outer.end());
    triangulate(outer, holes, tris);
  }
  // A tiny or pinched piece can triangulate into flat triangles (which MeshBuilder drops) and
  // leave part of the segment uncovered: when the triangles with an area cover less than 90 %
  // of the segment's own grid triangles' area, the segment keeps its grid triangles instead.
  auto area = [&](size_t a, size_t b, size_t c) {
    const Eigen::Vector3d pa(xyz[3 * a], xyz[3 * a + 1], xyz[3 * a + 2]),
        pb(xyz[3 * b], xyz[3 * b + 1], xyz[3 * b + 2]), pc(xyz[3 * c], xyz[3 * c + 1], xyz[3 * c + 2]);
    const double longest = std::max({(pb - pa).norm(), (pc - pa).norm(), (pc - pb).norm()});
    const double a2 = (pb - pa).cross(pc - pa).norm();
    return longest > 0 && a2 / longest >= 1e-8 ? 0.5 * a2 : 0.0;
  };
  double covered = 0;
  for (size_t t = 0; t + 2 < tris.size(); t += 3) covered += area(tris[t], tris[t + 1], tris[t + 2]);
  const size_t cols = static_cast<size_t>(mesh.cols);
  size_t r0 = SIZE_MAX, r1 = 0, c0 = SIZE_MAX, c1 = 0;
  for (size_t i = 0; i < count; ++i) {
    r0 = std::min(r0, e[i].from / cols), r1 = std::max(r1, e[i].from / cols);
    c0 = std::min(c0, e[i].from % cols), c1 = std::max(c1, e[i].from % cols);
  }
  std::vector<size_t> grid;
  double full = 0;
  for (size_t r = r0; r <= r1 && r + 1 < static_cast<size_t>(mesh.rows); ++r)
    for (size_t c = c0; c <= c1 && c + 1 < cols; ++c) {
      const size_t a = r * cols + c;
      if (triangle_in_segment(mesh, seg.label, a, kTriUpper, k)) {
        grid.insert(grid.end(), {a, a + 1, a + cols + 1});
        full += area(a, a + 1, a + cols + 1);
      }
      if (triangle_in_segment(mesh, seg.label, a, kTriLower, k)) {
        grid.insert(grid.end(), {a, a + cols + 1, a + cols});
        full += area(a, a + cols + 1, a + cols);
      }
    }
  if (covered < 0.9 * full) tris = std::move(grid);
}

}  // namespace

PlanarMesh polygons(const Mesh& mesh, const Segmentation& seg, const std::vector<float>& xyz,
                    const SimplifyParams& params, const Exec& exec, PlanarMesh reuse) {
  MeshBuilder out(xyz, seg, std::move(reuse));
  if (mesh.rows < 2 || mesh.cols < 2) return out.take();
  std::vector<HalfEdge> edges = boundary_edges(mesh, seg.label);
  std::stable_sort(edges.begin(), edges.end(),
                   [](const HalfEdge& a, const HalfEdge& b) { return a.segment < b.segment; });
  std::vector<size_t> lo;  // start of each segment's run of edges
  for (size_t i = 0; i < edges.size(); ++i)
    if (i == 0 || edges[i].segment != edges[i - 1].segment) lo.push_back(i);
  lo.push_back(edges.size());
  const size_t runs = lo.size() - 1;
  // The seams are built on grid vertices: their vertices stay in the simplified boundaries,
  // so each seam triangle shares its vertices (and its edges along a segment's boundary) with
  // the planar triangles beside it.
  const std::vector<size_t> seams = seam_triangles(mesh, seg, xyz, params, exec);
  std::vector<char> pinned(xyz.size() / 3, 0);
  for (size_t g : seams) pinned[g] = 1;
  // One task per segment; the triangles are then added in segment order (deterministic).
  std::vector<std::vector<size_t>> tris(runs);
  const size_t n = xyz.size() / 3;
  tbb::enumerable_thread_specific<std::vector<int32_t>> first_out(
      [n] { return std::vector<int32_t>(n, -1); });
  przybylski::parallel_for_tasks(exec, runs, [&](size_t r) {
    segment_triangles(mesh, seg, xyz, params, pinned, &edges[lo[r]], lo[r + 1] - lo[r],
                      first_out.local(), tris[r]);
  });
  for (size_t r = 0; r < runs; ++r) {
    const int32_t k = edges[lo[r]].segment;
    for (size_t t = 0; t + 2 < tris[r].size(); t += 3)
      out.add_grid_triangle(tris[r][t], tris[r][t + 1], tris[r][t + 2], k);
  }
  add_seams(out, seams);
  return out.take();
}

}  // namespace dualmap::simplify_detail
