// Stage 7, mode "squares" (§4): maximal square regions of grid cells inside a segment become
// triangle fans around the square's centre.
#include <Eigen/Core>
#include <algorithm>

#include "host/seg/przybylski/segment_points.hpp"
#include "host/seg/przybylski/tasks.hpp"
#include "host/simplify/mesh_builder.hpp"
#include "host/simplify/simplify.hpp"

namespace dualmap::simplify_detail {
namespace {

struct Square {
  int r, c, s;  ///< top-left cell and side, in cells
  int32_t segment;
};

/// A fan decided ahead of the output: its centre (a grid vertex for an even side, else the mean
/// of the central cell's corners) and its perimeter vertices (grid indices, in order round the
/// square; ring_size of them from ring_begin in a shared array, with the fate of each triangle
/// (centre, ring[i], ring[i + 1]) beside them).
struct Fan {
  size_t ring_begin = 0, ring_size = 0;
  size_t centre_vertex = 0;                                ///< even side
  Eigen::Vector3f centre_point = Eigen::Vector3f::Zero();  ///< odd side
};

// Bits of a cell's grid triangles: in the segment (its top-left vertex's), and their fates
// (MeshBuilder::triangle_fate) shifted by kUpperFate / kLowerFate.
constexpr uint8_t kUpperIn = 1, kLowerIn = 2;
constexpr int kUpperFate = 2, kLowerFate = 4;

}  // namespace

PlanarMesh squares(const Mesh& mesh, const Segmentation& seg, const std::vector<float>& xyz,
                   const SimplifyParams& params, const Exec& exec, PlanarMesh reuse) {
  const int rows = mesh.rows, cols = mesh.cols;
  MeshBuilder out(xyz, seg, std::move(reuse));
  if (rows < 2 || cols < 2) return out.take();
  const int crows = rows - 1, ccols = cols - 1;
  auto vid = [&](int r, int c) { return static_cast<size_t>(r) * cols + c; };
  auto cid = [&](int r, int c) { return static_cast<size_t>(r) * ccols + c; };
  // Scratch kept across calls on this thread (no fresh pages per scan); the work items use the
  // pointers, never the thread_locals (which would be their own thread's).
  static thread_local std::vector<int32_t> cell_seg_buffer;
  static thread_local std::vector<uint8_t> cell_tri_buffer;
  static thread_local std::vector<char> taken_buffer, in_fan_buffer, corner_buffer;
  static thread_local przybylski::SegmentPoints cells_buffer;
  const size_t cells = static_cast<size_t>(crows) * ccols;
  cell_seg_buffer.resize(cells);
  cell_tri_buffer.resize(cells);
  taken_buffer.resize(cells);
  in_fan_buffer.resize(cells);
  int32_t* const cell_seg = cell_seg_buffer.data();
  uint8_t* const cell_tri = cell_tri_buffer.data();
  char* const taken = taken_buffer.data();
  char* const in_fan = in_fan_buffer.data();
  // A cell belongs to segment k when both its triangles do; cell_tri: which of its triangles
  // lie in its top-left vertex's segment. One row per task (a parallel_for over a few hundred
  // rows would be one chunk of the back-ends).
  std::vector<uint32_t> row_triangles(static_cast<size_t>(crows), 0);
  przybylski::parallel_for_tasks(exec, static_cast<size_t>(crows), [&](size_t rr) {
    const int r = static_cast<int>(rr);
    uint32_t in_row = 0;  // counted here: neighbouring rows' counts share a cache line
    for (int c = 0; c < ccols; ++c) {
      const size_t a = vid(r, c);
      const int32_t k = seg.label[a];
      const bool upper = triangle_in_segment(mesh, seg.label, a, kTriUpper, k);
      const bool lower = triangle_in_segment(mesh, seg.label, a, kTriLower, k);
      in_row += upper + lower;
      const size_t ci = cid(r, c);
      cell_seg[ci] = upper && lower ? k : 0;
      cell_tri[ci] = static_cast<uint8_t>(upper * kUpperIn + lower * kLowerIn);
      taken[ci] = 0;
      in_fan[ci] = 0;
    }
    row_triangles[rr] = in_row;
  });
  size_t grid_triangles = 0;
  for (uint32_t t : row_triangles) grid_triangles += t;
  // Greedy maximal squares, row-major: from each free cell the largest free square of one
  // segment with that cell as its top-left corner. A square only holds and only looks at cells
  // of its own segment, so each segment's squares are found on their own (one task per segment,
  // its cells in row-major order) and all of them, in row-major order of their top-left cells,
  // are those of one pass over the grid.
  const int count = seg.segment_count();
  przybylski::SegmentPoints& cells_of = cells_buffer;
  przybylski::group_by_label(exec, cell_seg, cells, count, cells_of);
  std::vector<std::vector<Square>> segment_fans(static_cast<size_t>(std::max(count, 0)));
  przybylski::parallel_for_tasks(exec, segment_fans.size(), [&](size_t t) {
    const int32_t k = static_cast<int32_t>(t) + 1;
    auto free_cell = [&](int rr, int cc) {
      return cell_seg[cid(rr, cc)] == k && !taken[cid(rr, cc)];
    };
    for (uint32_t m = cells_of.offset[t]; m < cells_of.offset[t + 1]; ++m) {
      const uint32_t ci = cells_of.index[m];
      if (taken[ci]) continue;
      const int r = static_cast<int>(ci / static_cast<uint32_t>(ccols));
      const int c = static_cast<int>(ci % static_cast<uint32_t>(ccols));
      int s = 1;
      for (;; ++s) {
        if (r + s >= crows || c + s >= ccols) break;
        bool ok = true;
        for (int q = 0; q <= s && ok; ++q) ok = free_cell(r + s, c + q) && free_cell(r + q, c + s);
        if (!ok) break;
      }
      for (int rr = r; rr < r + s; ++rr)
        for (int cc = c; cc < c + s; ++cc) {
          taken[cid(rr, cc)] = 1;
          in_fan[cid(rr, cc)] = s >= 2;
        }
      if (s >= 2) segment_fans[t].push_back({r, c, s, k});
    }
  });
  // The fates of the grid triangles outside every fan (the output keeps them), one row per work
  // item: they read only the vertex positions.
  przybylski::parallel_for_tasks(exec, static_cast<size_t>(crows), [&](size_t rr) {
    const int r = static_cast<int>(rr);
    for (int c = 0; c < ccols; ++c) {
      const size_t ci = cid(r, c);
      uint8_t bits = cell_tri[ci];
      if (in_fan[ci] || bits == 0) continue;
      const size_t a = vid(r, c);
      const int32_t k = seg.label[a];
      if (bits & kUpperIn) bits |= out.grid_triangle_fate(a, a + 1, a + cols + 1, k) << kUpperFate;
      if (bits & kLowerIn) bits |= out.grid_triangle_fate(a, a + cols + 1, a + cols, k) << kLowerFate;
      cell_tri[ci] = bits;
    }
  });
  std::vector<Square> fans;
  for (const std::vector<Square>& list : segment_fans) fans.insert(fans.end(), list.begin(), list.end());
  std::sort(fans.begin(), fans.end(), [&](const Square& a, const Square& b) {
    return cid(a.r, a.c) < cid(b.r, b.c);
  });
  // A perimeter vertex of a fan is kept when it is a fan corner or touches a cell outside every
  // fan: then both sides of every fan edge use the same vertices (no T-junctions).
  corner_buffer.assign(static_cast<size_t>(rows) * cols, 0);
  char* const corner = corner_buffer.data();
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
  // Each fan's ring, centre and triangle fates, one task per fan (they only read); a ring has at
  // most 4 s vertices, so fan f's part of the shared arrays starts at 4 x the sides before it.
  std::vector<Fan> decided(fans.size());
  size_t ring_room = 0;
  for (size_t f = 0; f < fans.size(); ++f) {
    decided[f].ring_begin = ring_room;
    ring_room += 4 * static_cast<size_t>(fans[f].s);
  }
  static thread_local std::vector<size_t> ring_buffer;
  static thread_local std::vector<uint8_t> fate_buffer;
  ring_buffer.resize(ring_room);
  fate_buffer.resize(ring_room);
  size_t* const rings = ring_buffer.data();
  uint8_t* const fates = fate_buffer.data();
  przybylski::parallel_for_tasks(exec, fans.size(), [&](size_t f) {
    const Square& q = fans[f];
    Fan& fan = decided[f];
    size_t* const ring = rings + fan.ring_begin;
    size_t m = 0;
    for (int c = q.c; c < q.c + q.s; ++c)
      if (keep(q.r, c)) ring[m++] = vid(q.r, c);
    for (int r = q.r; r < q.r + q.s; ++r)
      if (keep(r, q.c + q.s)) ring[m++] = vid(r, q.c + q.s);
    for (int c = q.c + q.s; c > q.c; --c)
      if (keep(q.r + q.s, c)) ring[m++] = vid(q.r + q.s, c);
    for (int r = q.r + q.s; r > q.r; --r)
      if (keep(r, q.c)) ring[m++] = vid(r, q.c);
    fan.ring_size = m;
    Eigen::Vector3d centre;
    if (q.s % 2 == 0) {
      fan.centre_vertex = vid(q.r + q.s / 2, q.c + q.s / 2);
      centre = out.grid_at(fan.centre_vertex);
    } else {  // the middle of the central cell: the mean of its corners (on the plane too)
      const int r0 = q.r + q.s / 2, c0 = q.c + q.s / 2;
      Eigen::Vector3f mean = Eigen::Vector3f::Zero();
      for (size_t g : {vid(r0, c0), vid(r0, c0 + 1), vid(r0 + 1, c0), vid(r0 + 1, c0 + 1)})
        mean += Eigen::Vector3f(xyz[3 * g], xyz[3 * g + 1], xyz[3 * g + 2]);
      fan.centre_point = mean / 4.0f;
      centre = fan.centre_point.cast<double>();
    }
    const Eigen::Vector3d& n = seg.planes[q.segment - 1].n;
    for (size_t i = 0; i < m; ++i)
      fates[fan.ring_begin + i] =
          MeshBuilder::triangle_fate(centre, out.grid_at(ring[i]), out.grid_at(ring[(i + 1) % m]),
                                     n);
  });
  for (size_t f = 0; f < fans.size(); ++f) {
    const Square& q = fans[f];
    const Fan& fan = decided[f];
    const size_t* const ring = rings + fan.ring_begin;
    const uint8_t* const fate = fates + fan.ring_begin;
    const size_t m = fan.ring_size;
    const uint32_t centre = q.s % 2 == 0 ? out.grid_vertex(fan.centre_vertex)
                                         : out.new_vertex(fan.centre_point);
    for (size_t i = 0; i < m; ++i)
      out.add_decided_triangle(centre, out.grid_vertex(ring[i]),
                               out.grid_vertex(ring[(i + 1) % m]), q.segment, fate[i]);
  }
  // Every other triangle of a segment stays as it was.
  for (int r = 0; r < crows; ++r)
    for (int c = 0; c < ccols; ++c) {
      const size_t ci = cid(r, c);
      const uint8_t bits = cell_tri[ci];
      if (in_fan[ci] || bits == 0) continue;
      const size_t a = vid(r, c);
      const int32_t k = seg.label[a];
      if (bits & kUpperIn)
        out.add_decided_grid_triangle(a, a + 1, a + cols + 1, k, (bits >> kUpperFate) & 3u);
      if (bits & kLowerIn)
        out.add_decided_grid_triangle(a, a + cols + 1, a + cols, k, (bits >> kLowerFate) & 3u);
    }
  add_seams(out, mesh, seg, xyz, params, exec);
  return out.take();
}

}  // namespace dualmap::simplify_detail
