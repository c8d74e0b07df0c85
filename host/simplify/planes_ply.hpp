#pragma once
// DIR/planes.ply: the refined, simplified planar mesh (stages 6-7) as a PLY file.
#include <string>

#include "host/simplify/simplify.hpp"

namespace dualmap {

/// Writes `pm` atomically as binary little-endian PLY: vertices x y z (float) with the colour
/// of their segment (the same colours as DIR/segments.ply), faces with their segment id: the
/// planar triangles, then the seam triangles (PlanarMesh::seam_tri) with segment id 0.
/// Throws Error(path, ...) on failure.
void write_planes_ply(const std::string& path, const PlanarMesh& pm);

}  // namespace dualmap
