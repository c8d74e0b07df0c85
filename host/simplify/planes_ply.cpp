// DIR/planes.ply writer.
#include "host/simplify/planes_ply.hpp"

#include "host/io/ply.hpp"
#include "host/seg/outputs.hpp"

namespace dualmap {

void write_planes_ply(const std::string& path, const PlanarMesh& pm) {
  PlyMesh ply;
  ply.vertices = pm.xyz;
  ply.faces = pm.tri;
  ply.face_segment = pm.segment;
  // Seam triangles after the planar ones, segment id 0.
  ply.faces.insert(ply.faces.end(), pm.seam_tri.begin(), pm.seam_tri.end());
  ply.face_segment.resize(ply.faces.size() / 3, 0);
  // Every vertex belongs to the triangles of one segment (MeshBuilder never shares a vertex
  // between segments), so a per-vertex colour is the segment's colour.
  ply.colours.assign(pm.xyz.size(), 128);
  for (size_t t = 0; t < pm.triangle_count(); ++t) {
    const auto rgb = segment_colour(pm.segment[t]);
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) ply.colours[3 * pm.tri[3 * t + j] + k] = rgb[k];
  }
  write_ply(path, ply);
}

}  // namespace dualmap
