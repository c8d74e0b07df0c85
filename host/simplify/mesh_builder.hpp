#pragma once
// Collects the triangles of a PlanarMesh: grid vertices are copied once, on first use; new
// vertices (fan centres) are appended; every triangle is oriented counter-clockwise about its
// segment's plane normal.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "host/simplify/simplify.hpp"

namespace dualmap::simplify_detail {

class MeshBuilder {
 public:
  /// The grid-to-output index map is a per-thread buffer kept across calls (no fresh pages
  /// per scan): one MeshBuilder per thread at a time.
  /// The mesh is built in `reuse`'s buffers (emptied; their capacity kept).
  MeshBuilder(const std::vector<float>& grid_xyz, const Segmentation& seg, PlanarMesh reuse = {})
      : grid_(grid_xyz), seg_(seg), index_(index_buffer()), out_(std::move(reuse)) {
    index_.assign(grid_xyz.size() / 3, kNone);
    out_.xyz.clear();
    out_.tri.clear();
    out_.segment.clear();
    out_.seam_tri.clear();
  }
  /// Room for `vertices` vertices and `triangles` planar triangles without reallocation.
  void reserve(size_t vertices, size_t triangles) {
    out_.xyz.reserve(3 * vertices);
    out_.tri.reserve(3 * triangles);
    out_.segment.reserve(triangles);
  }

  /// Index of grid vertex g in the output (copied on first use).
  uint32_t grid_vertex(size_t g) {
    if (index_[g] == kNone) {
      index_[g] = static_cast<uint32_t>(out_.xyz.size() / 3);
      for (int k = 0; k < 3; ++k) out_.xyz.push_back(grid_[3 * g + k]);
    }
    return index_[g];
  }
  uint32_t new_vertex(const Eigen::Vector3f& p) {
    const uint32_t id = static_cast<uint32_t>(out_.xyz.size() / 3);
    for (int k = 0; k < 3; ++k) out_.xyz.push_back(p[k]);
    return id;
  }
  void add_grid_triangle(size_t a, size_t b, size_t c, int32_t segment) {
    add_triangle(grid_vertex(a), grid_vertex(b), grid_vertex(c), segment);
  }
  /// Adds output vertices a, b, c as a triangle of `segment`, flipped if needed so that its
  /// normal agrees with the segment plane's. A degenerate triangle (height below
  /// kMinHeight: refinement moved all three corners onto one intersection line, or the ear
  /// clipper cut a flat ear) covers no area and is left out.
  void add_triangle(uint32_t a, uint32_t b, uint32_t c, int32_t segment) {
    add_decided_triangle(a, b, c, segment,
                         triangle_fate(at(a), at(b), at(c), seg_.planes[segment - 1].n));
  }
  /// What add_triangle does with a triangle whose corners lie at pa, pb, pc (metres) in a
  /// segment of plane normal n: kKept when it is not degenerate, kFlipped when b and c swap.
  /// A plain function of the positions, so it can be decided ahead, on any thread.
  static constexpr uint8_t kKept = 1, kFlipped = 2;
  /// The longest of the triangle's three edge lengths, metres: the square root of the largest
  /// squared length, the same value as the largest of the three norms (sqrt is monotone and
  /// correctly rounded, and std::max picks the same element), with one square root for three.
  static double longest_edge(const Eigen::Vector3d& pa, const Eigen::Vector3d& pb,
                             const Eigen::Vector3d& pc) {
    return std::sqrt(
        std::max({(pb - pa).squaredNorm(), (pc - pa).squaredNorm(), (pc - pb).squaredNorm()}));
  }
  static uint8_t triangle_fate(const Eigen::Vector3d& pa, const Eigen::Vector3d& pb,
                               const Eigen::Vector3d& pc, const Eigen::Vector3d& n) {
    const Eigen::Vector3d nrm = (pb - pa).cross(pc - pa);
    const double longest = longest_edge(pa, pb, pc);
    if (!(longest > 0) || !(nrm.norm() / longest >= kMinHeight)) return 0;
    return nrm.dot(n) < 0 ? kKept | kFlipped : kKept;
  }
  /// The fate of grid triangle a, b, c (grid vertex indices) of `segment`, as add_triangle
  /// would decide it after copying the three vertices.
  uint8_t grid_triangle_fate(size_t a, size_t b, size_t c, int32_t segment) const {
    return triangle_fate(grid_at(a), grid_at(b), grid_at(c), seg_.planes[segment - 1].n);
  }
  /// add_triangle with its fate (triangle_fate of these corners) decided already.
  void add_decided_triangle(uint32_t a, uint32_t b, uint32_t c, int32_t segment, uint8_t fate) {
    if (!(fate & kKept)) return;
    if (fate & kFlipped) std::swap(b, c);
    out_.tri.push_back(a);  // three push_backs: cheaper than an insert of a list
    out_.tri.push_back(b);
    out_.tri.push_back(c);
    out_.segment.push_back(segment);
  }
  /// add_grid_triangle with its fate (grid_triangle_fate) decided already.
  void add_decided_grid_triangle(size_t a, size_t b, size_t c, int32_t segment, uint8_t fate) {
    add_decided_triangle(grid_vertex(a), grid_vertex(b), grid_vertex(c), segment, fate);
  }
  /// Adds grid vertices a, b, c as a seam triangle, facing the scan-frame origin (the sensor).
  void add_seam_triangle(size_t a, size_t b, size_t c) {
    uint32_t va = grid_vertex(a), vb = grid_vertex(b), vc = grid_vertex(c);
    const Eigen::Vector3d pa = at(va), pb = at(vb), pc = at(vc);
    if ((pb - pa).cross(pc - pa).dot(pa + pb + pc) > 0) std::swap(vb, vc);
    out_.seam_tri.insert(out_.seam_tri.end(), {va, vb, vc});
  }
  /// Grid vertex g's position (metres), as its output copy reads; safe on any thread.
  Eigen::Vector3d grid_at(size_t g) const {
    return {grid_[3 * g], grid_[3 * g + 1], grid_[3 * g + 2]};
  }
  PlanarMesh take() { return std::move(out_); }

 private:
  static constexpr uint32_t kNone = 0xffffffffu;
  static constexpr double kMinHeight = 1e-8;  ///< metres
  Eigen::Vector3d at(uint32_t v) const {
    return {out_.xyz[3 * v], out_.xyz[3 * v + 1], out_.xyz[3 * v + 2]};
  }
  static std::vector<uint32_t>& index_buffer() {
    static thread_local std::vector<uint32_t> buffer;
    return buffer;
  }
  const std::vector<float>& grid_;
  const Segmentation& seg_;
  std::vector<uint32_t>& index_;
  PlanarMesh out_;
};

/// The seam triangles of `seg` over `mesh` (positions `xyz`) that are at least
/// params.seam_min_height high, as grid-vertex triples (none when !params.close_seams).
std::vector<size_t> seam_triangles(const Mesh& mesh, const Segmentation& seg,
                                   const std::vector<float>& xyz, const SimplifyParams& params,
                                   const Exec& exec);

/// Adds seam triangles (grid-vertex triples from seam_triangles()) to `out`.
void add_seams(MeshBuilder& out, const std::vector<size_t>& seams);

/// Adds the seam triangles of `seg` over `mesh` (positions `xyz`, as the builder's)
/// (PlanarMesh::seam_tri).
void add_seams(MeshBuilder& out, const Mesh& mesh, const Segmentation& seg,
               const std::vector<float>& xyz, const SimplifyParams& params, const Exec& exec);

}  // namespace dualmap::simplify_detail
