#pragma once
// Writing a dual map to a folder: map.bt (OctoMap binary), planes.ply (planar triangles
// coloured by plane), voxels.ply (cubes of the occupied cells holding non-planar points),
// map.json (grid, bounds, counts, planes) and map.png (Embree render of planes + voxels).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "host/dualmap/dual_map.hpp"
#include "host/io/ply.hpp"

namespace dualmap {

/// RGB colour of plane `id` (a fixed, well-spread palette).
void plane_colour(int id, uint8_t rgb[3]);

/// The planar triangles as a PLY mesh (face_segment = plane id, vertex colours by plane).
PlyMesh planes_mesh(const DualMap& map);
/// Cubes (12 triangles) of every occupied leaf that holds non-planar points.
PlyMesh voxels_mesh(const DualMap& map);

/// The map.json document as text (pretty-printed JSON).
std::string map_json(const DualMap& map);

/// Where map.png is seen from (metres, map frame, z up).
struct RenderView {
  Eigen::Vector3d eye = Eigen::Vector3d(-1, -1, 1), centre = Eigen::Vector3d::Zero();
  double radius = 0.5;  ///< half the diagonal of the framed box, >= 0.5
  double near = 0.0;    ///< geometry closer to the eye than this is cut away (metres)
};
/// The view of geometry xyz (3 floats per vertex) chosen from its content: it frames the box of
/// the central 90% of the vertices on each axis (a scan is densest near its sensor; a few far
/// returns do not shrink the picture), 47 degrees above the horizon. A room (all vertices within
/// 12 m on x and y), or sensors (their mean) in the box's middle: from above its corner on the
/// sensors' side (-x,-y by default) at 2.2 radii, cutting away what is nearer than 0.35 radii
/// before the centre (the near walls and ceiling). A larger scene scanned from its edge: from
/// behind the sensors (the scanner's own direction of view) at 3 radii, aimed 30% of the
/// way back towards them, nothing cut. No vertices: the default view.
RenderView choose_render_view(const std::vector<float>& xyz,
                              const std::vector<Eigen::Vector3d>& sensors);

/// Renders planes (coloured by plane; planes facing down, ceilings, left out) and voxels (grey)
/// with Embree from choose_render_view, shaded by incidence; width x height RGB written as PNG.
void render_map_png(const std::string& path, const DualMap& map, int width = 960, int height = 720);

/// Writes all five files into `dir` (created when missing), each atomically.
/// Throws dualmap::Error naming the file that could not be written.
void write_dual_map(const std::string& dir, const DualMap& map);

}  // namespace dualmap
