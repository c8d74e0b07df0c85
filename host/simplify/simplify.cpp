// Stage 7 (§4) entry point, mode "none", and the triangle count.
#include "host/simplify/simplify.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <string>

#include "host/core/error.hpp"
#include "host/seg/przybylski/tasks.hpp"
#include "host/simplify/mesh_builder.hpp"

namespace dualmap {

SimplifyMode parse_simplify_mode(const std::string& name) {
  if (name == "none") return SimplifyMode::None;
  if (name == "squares") return SimplifyMode::Squares;
  if (name == "polygon") return SimplifyMode::Polygon;
  throw Error("--simplify", "unknown mode '" + name + "' (none, squares, polygon)");
}

const char* simplify_mode_name(SimplifyMode m) {
  switch (m) {
    case SimplifyMode::None: return "none";
    case SimplifyMode::Squares: return "squares";
    case SimplifyMode::Polygon: return "polygon";
  }
  return "?";
}

size_t planar_triangle_count(const Mesh& mesh, const std::vector<int32_t>& label) {
  size_t n = 0;
  for (int r = 0; r + 1 < mesh.rows; ++r)
    for (int c = 0; c + 1 < mesh.cols; ++c) {
      const size_t a = static_cast<size_t>(r) * mesh.cols + c;
      for (uint8_t t : {kTriUpper, kTriLower})
        n += simplify_detail::triangle_in_segment(mesh, label, a, t, label[a]);
    }
  return n;
}

namespace simplify_detail {

PlanarMesh plain(const Mesh& mesh, const Segmentation& seg, const std::vector<float>& xyz,
                 const SimplifyParams& params, const Exec& exec, PlanarMesh reuse) {
  MeshBuilder out(xyz, seg, std::move(reuse));
  const size_t cols = static_cast<size_t>(mesh.cols);
  for (int r = 0; r + 1 < mesh.rows; ++r)
    for (int c = 0; c + 1 < mesh.cols; ++c) {
      const size_t a = static_cast<size_t>(r) * cols + c;
      const int32_t k = seg.label[a];
      if (triangle_in_segment(mesh, seg.label, a, kTriUpper, k))
        out.add_grid_triangle(a, a + 1, a + cols + 1, k);
      if (triangle_in_segment(mesh, seg.label, a, kTriLower, k))
        out.add_grid_triangle(a, a + cols + 1, a + cols, k);
    }
  add_seams(out, mesh, seg, xyz, params, exec);
  return out.take();
}

std::vector<size_t> seam_triangles(const Mesh& mesh, const Segmentation& seg,
                                   const std::vector<float>& xyz, const SimplifyParams& params,
                                   const Exec& exec) {
  std::vector<size_t> seams;
  if (!params.close_seams || mesh.rows < 2 || mesh.cols < 2) return seams;
  const size_t cols = static_cast<size_t>(mesh.cols);
  auto at = [&](size_t g) { return Eigen::Vector3d(xyz[3 * g], xyz[3 * g + 1], xyz[3 * g + 2]); };
  // Rows in parallel, each into its own list; the lists are joined in row order.
  std::vector<std::vector<size_t>> by_row(static_cast<size_t>(mesh.rows - 1));
  // One row per task (parallel_for would make a few hundred rows one chunk).
  przybylski::parallel_for_tasks(exec, by_row.size(), [&](size_t r) {
    for (size_t c = 0; c + 1 < cols; ++c) {
      const size_t a = r * cols + c;
      if (mesh.tri[a] == 0) continue;
      // Most cells lie inside one segment or outside all: four equal corner labels make
      // neither of its triangles a seam.
      const int32_t l0 = seg.label[a];
      if (l0 == seg.label[a + 1] && l0 == seg.label[a + cols] && l0 == seg.label[a + cols + 1])
        continue;
      for (uint8_t t : {kTriUpper, kTriLower}) {
        if (!(mesh.tri[a] & t)) continue;
        const size_t b = t == kTriUpper ? a + 1 : a + cols, d = a + cols + 1;
        const int32_t la = seg.label[a], lb = seg.label[b], ld = seg.label[d];
        if (la <= 0 || lb <= 0 || ld <= 0 || (la == lb && lb == ld)) continue;
        const Eigen::Vector3d pa = at(a), pb = at(b), pd = at(d);
        const double area2 = (pb - pa).cross(pd - pa).norm();
        const double longest = MeshBuilder::longest_edge(pa, pb, pd);
        if (!(longest > 0) || !(area2 / longest >= params.seam_min_height)) continue;
        by_row[r].insert(by_row[r].end(), {a, b, d});
      }
    }
  });
  for (const std::vector<size_t>& row : by_row) seams.insert(seams.end(), row.begin(), row.end());
  return seams;
}

void add_seams(MeshBuilder& out, const std::vector<size_t>& seams) {
  for (size_t t = 0; t + 2 < seams.size(); t += 3)
    out.add_seam_triangle(seams[t], seams[t + 1], seams[t + 2]);
}

void add_seams(MeshBuilder& out, const Mesh& mesh, const Segmentation& seg,
               const std::vector<float>& xyz, const SimplifyParams& params, const Exec& exec) {
  add_seams(out, seam_triangles(mesh, seg, xyz, params, exec));
}

}  // namespace simplify_detail

PlanarMesh simplify_planes(const Mesh& mesh, const Segmentation& seg,
                           const std::vector<float>& xyz, SimplifyMode mode,
                           const SimplifyParams& params, const Exec& exec) {
  PlanarMesh out;
  simplify_planes(mesh, seg, xyz, mode, params, exec, out);
  return out;
}

void simplify_planes(const Mesh& mesh, const Segmentation& seg, const std::vector<float>& xyz,
                     SimplifyMode mode, const SimplifyParams& params, const Exec& exec,
                     PlanarMesh& out) {
  const size_t n = static_cast<size_t>(mesh.rows) * static_cast<size_t>(mesh.cols);
  if (seg.label.size() != n || mesh.tri.size() != n || xyz.size() != 3 * n)
    throw Error("simplify", "segmentation, mesh and vertex positions sizes disagree");
  for (int32_t l : seg.label)
    if (l < 0 || l > seg.segment_count())
      throw Error("simplify", "label " + std::to_string(l) + " has no plane");
  if (!(params.sigma_p >= 0.0f)) throw Error("simplify", "sigma_p must be >= 0");
  switch (mode) {
    case SimplifyMode::None:
      out = simplify_detail::plain(mesh, seg, xyz, params, exec, std::move(out));
      return;
    case SimplifyMode::Squares:
      out = simplify_detail::squares(mesh, seg, xyz, params, exec, std::move(out));
      return;
    case SimplifyMode::Polygon:
      out = simplify_detail::polygons(mesh, seg, xyz, params, exec, std::move(out));
      return;
  }
}

}  // namespace dualmap
