// Stage 7, mode "squares" (§4): maximal square regions of grid cells inside a segment become
// triangle fans around the square's centre.
#include <Eigen/Core>

#include "host/simplify/mesh_builder.hpp"
#include "host/simplify/simplify.hpp"

namespace dualmap::simplify_detail {
namespace {

struct Square {
  int r, c, s;  ///< top-left cell and side, in cells
  int32_t segment;
};

}  // namespace

PlanarMesh squares(const Mesh& mesh, const Segmentation& seg, const std::vector<float>& xyz,
                   const SimplifyParams& params, const Exec& exec) {
  const int rows = mesh.rows, cols = mesh.cols;
  MeshBuilder out(xyz, seg);
  if (rows < 2 || cols < 2) return out.take();
  const int crows = rows - 1, ccols = cols - 1;
  auto vid = [&](int r, int c) { return static_cast<size_t>(r) * cols + c; };
  auto cid = [&](int r, int c) { return static_cast<size_t>(r) * ccols + c; };
  // Scratch kept across calls on this thread (no fresh pages per scan).
  static thread_local std::vector<int32_t> cell_seg;
  static thread_local std::vector<char> taken, in_fan, corner;
  const size_t cells = static_cast<size_t>(crows) * ccols;
  // A cell belongs to segment k when both its triangles do.
  cell_seg.resize(cells);
  std::vector<uint32_t> row_triangles(static_cast<size_t>(crows), 0);
  int32_t* const cell_out = cell_seg.data();  // the work items' view (not their thread_local)
  parallel_for(exec, static_cast<size_t>(crows), [&](size_t rr) {  // one row per work item
    const int r = static_cast<int>(rr);
    for (int c = 0; c < ccols; ++c) {
      const size_t a = vid(r, c);
      const int32_t k = seg.label[a];
      const bool upper = triangle_in_segment(mesh, seg.label, a, kTriUpper, k);
      const bool lower = triangle_in_segment(mesh, seg.label, a, kTriLower, k);
      row_triangles[rr] += upper + lower;
      cell_out[cid(r, c)] = upper && lower ? k : 0;
    }
  });
  size_t grid_triangles = 0;
  for (uint32_t t : row_triangles) grid_triangles += t;
  // Greedy maximal squares, row-major: from each free cell the largest free square of one
  // segment with that cell as its top-left corner.
  taken.assign(cells, 0);
  in_fan.assign(cells, 0);
  std::vector<Square> fans;
  for (int r = 0; r < crows; ++r)
    for (int c = 0; c < ccols; ++c) {
      const int32_t k = cell_seg[cid(r, c)];
      if (k == 0 || taken[cid(r, c)]) continue;
      auto free_cell = [&](int rr, int cc) {
        return cell_seg[cid(rr, cc)] == k && !taken[cid(rr, cc)];
      };
      int s = 1;
      for (;; ++s) {
        if (r + s >= crows || c + s >= ccols) break;
        bool ok = true;
        for (int t = 0; t <= s && ok; ++t) ok = free_cell(r + s, c + t) && free_cell(r + t, c + s);
        if (!ok) break;
      }
      for (int rr = r; rr < r + s; ++rr)
        for (int cc = c; cc < c + s; ++cc) {
          taken[cid(rr, cc)] = 1;
          in_fan[cid(rr, cc)] = s >= 2;
        }
      if (s >= 2) fans.push_back({r, c, s, k});
    }
  // A perimeter vertex of a fan is kept when it is a fan corner or touches a cell outside every
  // fan: then both sides of every fan edge use the same vertices (no T-junctions).
  corner.assign(static_cast<size_t>(rows) * cols, 0);
  // At most every grid vertex plus a centre per fan, and no more triangles than the grid's.
  out.reserve(static_cast<size_t>(rows) * cols + fans.size(), grid_triangles);
  for (const Square& q : fans)
    for (int dr : {0, q.s})
      for (int dc : {0, q.s}) corner[vid(q.r + dr, q.c + dc)] = 1;
  auto keep = [&](int r, int c) {
    if (corner[vid(r, c)]) return true;
    for (int dr : {-1, 0})
      for (int dc : {-1, 0}) {
        const int rr = r + dr, cc = c + dc;
        if (rr < 0 || cc < 0 || rr >= crows || cc >= ccols || !in_fan[cid(rr, cc)]) return true;
      }
    return false;
  };
  std::vector<size_t> ring;
  for (const Square& q : fans) {
    ring.clear();
    for (int c = q.c; c < q.c + q.s; ++c)
      if (keep(q.r, c)) ring.push_back(vid(q.r, c));
    for (int r = q.r; r < q.r + q.s; ++r)
      if (keep(r, q.c + q.s)) ring.push_back(vid(r, q.c + q.s));
    for (int c = q.c + q.s; c > q.c; --c)
      if (keep(q.r + q.s, c)) ring.push_back(vid(q.r + q.s, c));
    for (int r = q.r + q.s; r > q.r; --r)
      if (keep(r, q.c)) ring.push_back(vid(r, q.c));
    uint32_t centre;
    if (q.s % 2 == 0) {
      centre = out.grid_vertex(vid(q.r + q.s / 2, q.c + q.s / 2));
    } else {  // the middle of the central cell: the mean of its corners (on the plane too)
      const int r0 = q.r + q.s / 2, c0 = q.c + q.s / 2;
      Eigen::Vector3f m = Eigen::Vector3f::Zero();
      for (size_t g : {vid(r0, c0), vid(r0, c0 + 1), vid(r0 + 1, c0), vid(r0 + 1, c0 + 1)})
        m += Eigen::Vector3f(xyz[3 * g], xyz[3 * g + 1], xyz[3 * g + 2]);
      centre = out.new_vertex(m / 4.0f);
    }
    for (size_t i = 0; i < ring.size(); ++i)
      out.add_triangle(centre, out.grid_vertex(ring[i]),
                       out.grid_vertex(ring[(i + 1) % ring.size()]), q.segment);
  }
  // Every other triangle of a segment stays as it was.
  for (int r = 0; r < crows; ++r)
    for (int c = 0; c < ccols; ++c) {
      if (in_fan[cid(r, c)]) continue;
      const size_t a = vid(r, c);
      const int32_t k = seg.label[a];
      if (triangle_in_segment(mesh, seg.label, a, kTriUpper, k))
        out.add_grid_triangle(a, a + 1, a + cols + 1, k);
      if (triangle_in_segment(mesh, seg.label, a, kTriLower, k))
        out.add_grid_triangle(a, a + cols + 1, a + cols, k);
    }
  add_seams(out, mesh, seg, xyz, params, exec);
  return out.take();
}

}  // namespace dualmap::simplify_detail
