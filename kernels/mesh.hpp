#pragma once
// Kernel "mesh": the implicit triangle mesh of an organized scan (Przybylski & Putz §3).
// Cell (r, c) spans vertices (r,c), (r,c+1), (r+1,c), (r+1,c+1) and holds two triangles:
//   kTriUpper = (r,c), (r,c+1), (r+1,c+1)      kTriLower = (r,c), (r+1,c), (r+1,c+1)
// A triangle is valid when all three vertices are valid, no edge is longer than
// max_edge + max_edge_rel * range, and |dot(unit(p_rc), triangle normal)| >= min_cos_view
// (rejects the grazing triangles that bridge a depth jump).
// Vertex adjacency follows the edges of valid triangles: the 6 neighbours of (r,c) are
// the offsets in kNeighbourOffsets, bit k of Mesh::nbr set when that edge belongs to a valid
// triangle.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "kernels/backend.hpp"
#include "shaders/shared.h"

namespace dualmap {

struct Scan;

inline constexpr uint8_t kTriUpper = 1;
inline constexpr uint8_t kTriLower = 2;

/// (drow, dcol) of the 6 possible mesh neighbours of a vertex, in bit order of Mesh::nbr.
inline constexpr int kNeighbourOffsets[6][2] = {{0, 1}, {1, 1}, {1, 0}, {0, -1}, {-1, -1}, {-1, 0}};

struct MeshParams {
  float max_edge = 0.05f;       ///< metres, absolute part of the edge-length limit
  float max_edge_rel = 0.05f;   ///< fraction of the vertex range added to the limit
  float min_cos_view = 0.10f;   ///< |cos| between the viewing ray and the triangle normal
};

/// The mesh of a rows x cols scan. tri has one entry per vertex index r*cols+c (flags of the
/// cell whose top-left corner it is; 0 in the last row and column); nbr one per vertex.
struct Mesh {
  int rows = 0;
  int cols = 0;
  std::vector<uint8_t> tri;
  std::vector<uint8_t> nbr;
  size_t triangle_count() const;
};

/// Where the kernels put the sensor: the origin of the scan frame, (0, 0, 0). Scan::xyz is in
/// the scan frame and Scan::viewpoint maps that frame to the world (host/core/scan.hpp), so the
/// sensor sits at the frame's origin whatever the viewpoint (ignoring the few-cm tilt-axis
/// offset, which changes viewing angles by < 1 degree beyond 3 m).
Eigen::Vector3f sensor_origin(const Scan& scan);

/// Builds the mesh of `scan` (viewing rays from sensor_origin(scan)) on exec's back-end.
/// Edge limit uses the range (distance to sensor_origin) of the nearer end of each edge.
/// Throws dualmap::Error when scan.xyz does not hold 3 x rows x cols floats, for parameters
/// out of range, and for a back-end this build cannot run. Empty grids give an empty mesh.
/// Defaults and why they suit SICK LMS 200 and Kinect-class scans: docs/kernels.md.
Mesh build_mesh(const Exec& exec, const Scan& scan, const MeshParams& params = {});

/// The argument checks of build_mesh: throws dualmap::Error as it does.
void check_mesh_inputs(const Scan& scan, const MeshParams& params);

/// The GPU/element-function form of (scan geometry, params); used by the Vulkan dispatch.
gpu::MeshParamsGpu mesh_params_gpu(const Scan& scan, const MeshParams& params);

}  // namespace dualmap
