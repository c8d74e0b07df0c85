#pragma once
// Stage 7 of Przybylski & Putz (§4 "triangle mesh simplifying"), for any Segmentation: each
// planar segment's part of the scan mesh becomes a smaller set of triangles.
//   none     the segment's own mesh triangles (all three vertices in the segment)
//   squares  the paper's method: maximal square regions of grid cells inside the segment become
//            triangle fans (centre + perimeter vertices); boundary vertices are kept
//   polygon  each segment's boundary loops (outer and holes), simplified by Douglas-Peucker
//            within sigma_p in the plane, ear-clipped into triangles
#include <cstdint>
#include <string>
#include <vector>

#include "host/seg/segmentation.hpp"
#include "kernels/backend.hpp"
#include "kernels/mesh.hpp"

namespace dualmap {

enum class SimplifyMode { None, Squares, Polygon };

/// "none" | "squares" | "polygon"; throws Error("--simplify", ...) for anything else.
SimplifyMode parse_simplify_mode(const std::string& name);
const char* simplify_mode_name(SimplifyMode m);

/// A triangle mesh of planar segments.
struct PlanarMesh {
  std::vector<float> xyz;         ///< 3 per vertex, metres
  std::vector<uint32_t> tri;      ///< 3 vertex indices per triangle, counter-clockwise seen
                                  ///< from the side the plane normal points to
  std::vector<int32_t> segment;   ///< per triangle: its segment, 1..K
  /// Seam triangles (3 vertex indices each, facing the sensor at the scan-frame origin): the
  /// scan-mesh triangles whose vertices all lie in segments but not in one, where refinement
  /// left them wider than SimplifyParams::seam_min_height. They close the gaps between
  /// neighbouring segments (a step, a seam whose intersection line was beyond sigma_p); they
  /// are not planar triangles and not in triangle_count().
  std::vector<uint32_t> seam_tri;
  size_t triangle_count() const { return segment.size(); }
  size_t seam_count() const { return seam_tri.size() / 3; }
  size_t vertex_count() const { return xyz.size() / 3; }
};

struct SimplifyParams {
  /// sigma_p, metres: the polygon mode's boundary simplification tolerance (every dropped
  /// boundary vertex is within sigma_p of the simplified boundary, in the plane). Default
  /// 0.05 m, as RefineParams::sigma_p.
  float sigma_p = 0.05f;
  /// Add the seam triangles (PlanarMesh::seam_tri). Default on.
  bool close_seams = true;
  /// Seam triangles whose height (twice the area over the longest edge) is below this are flat
  /// after refinement (both sides on the planes' intersection line) and left out: no
  /// degenerate triangle is written. Metres. Default 1e-4 m.
  float seam_min_height = 1e-4f;
};

/// The planar mesh of `seg` over `mesh` in the given mode. `xyz` holds the vertex positions, 3
/// per scan vertex (normally refine_segments()' output, so that every segment vertex lies on
/// its plane). Throws Error("simplify", ...) when the sizes disagree or a label has no plane.
/// The seams (and the polygon mode's segments) are found in parallel on exec's CPU back-end;
/// the result does not depend on the back-end or thread count.
PlanarMesh simplify_planes(const Mesh& mesh, const Segmentation& seg,
                           const std::vector<float>& xyz, SimplifyMode mode,
                           const SimplifyParams& params = {},
                           const Exec& exec = Exec{Backend::Serial, 1});

/// The same into `out`, reusing the buffers `out` holds from an earlier call (any scan size):
/// no fresh pages for a caller that simplifies scan after scan with one PlanarMesh. The result
/// is the same as a fresh call's. Throws as above, `out` unchanged then.
void simplify_planes(const Mesh& mesh, const Segmentation& seg, const std::vector<float>& xyz,
                     SimplifyMode mode, const SimplifyParams& params, const Exec& exec,
                     PlanarMesh& out);

/// Number of mesh triangles whose three vertices lie in one segment (mode none's count).
size_t planar_triangle_count(const Mesh& mesh, const std::vector<int32_t>& label);

/// Distance from points to a planar mesh, each point to the triangles of its own segment.
struct SurfaceDistance {
  double max = 0.0, mean = 0.0;  ///< metres
  size_t points = 0;             ///< points measured
  size_t beyond = 0;             ///< points farther than the `limit` passed in
  size_t flat = 0;               ///< vertices only on flat triangles (not measured, see below)
};

/// For every scan vertex incident to at least one triangle of its segment (in `mesh`, labels
/// of `seg`), the distance from points[i] (3 floats per vertex) to the nearest triangle of the
/// same segment in `pm`: the one-sided Hausdorff distance from the original planar surface to
/// the simplified one. Vertices whose segment has no triangle in `pm` count as infinitely far.
/// A triangle of the original surface counts only if it has an area at `points` (height >=
/// 1e-6 m; the simplifier drops the others); vertices of none such are counted in `flat`.
SurfaceDistance distance_to_planar_mesh(const Mesh& mesh, const Segmentation& seg,
                                        const std::vector<float>& points, const PlanarMesh& pm,
                                        double limit);

namespace simplify_detail {
/// True when triangle t (kTriUpper / kTriLower) of the cell at vertex index a lies in segment k.
inline bool triangle_in_segment(const Mesh& mesh, const std::vector<int32_t>& label, size_t a,
                                uint8_t t, int32_t k) {
  if (k <= 0 || !(mesh.tri[a] & t)) return false;
  const size_t cols = static_cast<size_t>(mesh.cols);
  const size_t other = (t == kTriUpper) ? a + 1 : a + cols;
  return label[a] == k && label[other] == k && label[a + cols + 1] == k;
}
/// The three modes; each builds its result in `reuse`'s buffers (emptied first).
PlanarMesh squares(const Mesh& mesh, const Segmentation& seg, const std::vector<float>& xyz,
                   const SimplifyParams& params, const Exec& exec, PlanarMesh reuse = {});
PlanarMesh polygons(const Mesh& mesh, const Segmentation& seg, const std::vector<float>& xyz,
                    const SimplifyParams& params, const Exec& exec, PlanarMesh reuse = {});
PlanarMesh plain(const Mesh& mesh, const Segmentation& seg, const std::vector<float>& xyz,
                 const SimplifyParams& params, const Exec& exec, PlanarMesh reuse = {});
}  // namespace simplify_detail

}  // namespace dualmap
