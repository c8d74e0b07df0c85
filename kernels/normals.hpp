#pragma once
// Kernel "normals": per-vertex unit normals on the scan mesh, oriented toward the sensor
// (sensor_origin(scan), kernels/mesh.hpp),
// plus a planarity score. Two methods:
//  - Triangle: area-weighted sum of the normals of the valid incident triangles.
//  - Pca: smallest eigenvector of the covariance of a k x k window of mesh-connected
//    neighbours (closed-form 3x3 symmetric eigen-solver shared with GLSL).
// Vertices with no valid triangle (or too few PCA neighbours) get a NaN normal.
#include <vector>

#include "kernels/backend.hpp"
#include "kernels/mesh.hpp"

namespace dualmap {

enum class NormalMethod { Triangle, Pca };

struct NormalParams {
  /// Pca (window 5) is the default: 3-4x smaller angle error than Triangle on walls with 5-15 mm
  /// range noise (docs/kernels.md, test NormalAccuracy).
  NormalMethod method = NormalMethod::Pca;
  int window = 5;  ///< k for the PCA window (odd, 3..9)
  int min_points = 4;  ///< PCA: fewest mesh-connected window points for a normal (>= 3);
                       ///< 4 = a grid corner with window 3 still gets one
};

struct Normals {
  std::vector<float> n;          ///< 3 per vertex, unit length or NaN
  std::vector<float> planarity;  ///< per vertex; curvature lambda0/(l0+l1+l2) for Pca,
                                 ///< 1 - |mean of incident unit normals| for Triangle
};

/// Normals of every vertex of `scan` on `mesh` (built from the same scan), oriented toward
/// sensor_origin(scan) (kernels/mesh.hpp). Element functions: kernels/normals_element.hpp;
/// accuracy of both methods and why the default: docs/kernels.md. Throws dualmap::Error when the mesh does not match
/// the scan, for a window that is even or outside 3..9, min_points < 3, and for a back-end this
/// build cannot run. Vertices without a normal get NaN (see above).
Normals estimate_normals(const Exec& exec, const Scan& scan, const Mesh& mesh,
                         const NormalParams& params = {});

/// estimate_normals into a caller-owned `out`, for pipelines that process scan after scan:
/// out.n and out.planarity are resized to the scan (no allocation, no zero fill and no page
/// faults when a previous scan had the same size) and every element is overwritten. Same
/// results as estimate_normals, bit for bit; throws as it does (out is then unspecified).
void estimate_normals_into(const Exec& exec, const Scan& scan, const Mesh& mesh,
                           const NormalParams& params, Normals& out);

/// build_mesh and estimate_normals with the Triangle method in one pass over the grid (each
/// triangle's cross product serves both the mesh's viewing-angle test and the normals).
/// Same results as the two calls, bit for bit; throws as they do.
struct MeshAndNormals {
  Mesh mesh;
  Normals normals;
};
MeshAndNormals build_mesh_and_normals(const Exec& exec, const Scan& scan,
                                      const MeshParams& params = {});

/// The same into existing objects: their storage is reused (no allocation when a previous
/// scan had the same size), for pipelines that process scan after scan.
void build_mesh_and_normals(const Exec& exec, const Scan& scan, const MeshParams& params,
                            Mesh& mesh, Normals& normals);

/// The GPU/element-function form of (scan geometry, params); used by the Vulkan dispatch.
gpu::NormalParamsGpu normal_params_gpu(const Scan& scan, const NormalParams& params);

}  // namespace dualmap
