// Shared by C++ (kernels/) and GLSL (shaders/*.comp): binding numbers, workgroup size and
// parameter structs. Only plain scalar types and fixed-size arrays, laid out std430-compatible.
#ifndef DUALMAP_SHADERS_SHARED_H
#define DUALMAP_SHADERS_SHARED_H

#ifdef __cplusplus
#include <cstdint>
namespace dualmap::gpu {
using uint = uint32_t;
#endif

#define DUALMAP_WORKGROUP_SIZE 64

// GLSL: the item of this invocation. kernels/vulkan/dispatch.cpp launches a grid of
// ceil(n / DUALMAP_WORKGROUP_SIZE) groups, split over y when x exceeds the device's limit.
#ifndef __cplusplus
#define DUALMAP_ITEM_INDEX() \
  (gl_GlobalInvocationID.y * (gl_NumWorkGroups.x * DUALMAP_WORKGROUP_SIZE) + gl_GlobalInvocationID.x)

// GLSL: specialisation constant 0, the mode of a shader that has several (normals:
// NormalParamsGpu::method; planarity, octree_keys: their push constants' `mode`). The host
// passes the same value as the pipeline's variant (kernels/vulkan/dispatch.hpp) and the
// shaders branch on this constant, not on the push constant, so the driver drops the other
// modes' code when it builds the pipeline: on lavapipe, octree_keys' point codes ran 5x and
// the Triangle normals 1.6-1.8x slower with the unused modes' loops and arrays beside them.
layout(constant_id = 0) const uint DUALMAP_VARIANT = 0u;
#endif

// Push constants of the Vulkan layer's own test kernel (shaders/vk_saxpy.comp):
// y[i] = a * x[i] + y[i] for i < n.
struct VkSaxpyPush {
  uint n;
  float a;
};

// ---- Kernel parameter structs (std430 / push-constant friendly: 4-byte scalars in rows of 16
// bytes, explicit padding). C++ fills them in kernels/<name>.cpp; the element functions in
// kernels/<name>_element.hpp and their GLSL twins read them.

// Kernel "mesh" (kernels/mesh_element.hpp). 48 bytes.
struct MeshParamsGpu {
  uint rows;
  uint cols;
  uint pad0;
  uint pad1;
  float origin_x;      // sensor origin (viewing rays start here), metres
  float origin_y;
  float origin_z;
  float max_edge;      // metres, absolute part of the edge-length limit
  float max_edge_rel;  // times the range of the nearer edge end, added to the limit
  float min_cos_view;  // |cos| between viewing ray of (r,c) and triangle normal
  float pad2;
  float pad3;
};

#define DUALMAP_NORMALS_TRIANGLE 0u
#define DUALMAP_NORMALS_PCA 1u
#define DUALMAP_PCA_MAX_WINDOW 9
#define DUALMAP_PCA_MAX_CELLS 81

// Kernel "normals" (kernels/normals_element.hpp). 32 bytes.
struct NormalParamsGpu {
  uint rows;
  uint cols;
  uint method;  // DUALMAP_NORMALS_TRIANGLE or DUALMAP_NORMALS_PCA
  uint window;  // odd, 3..DUALMAP_PCA_MAX_WINDOW
  float origin_x;
  float origin_y;
  float origin_z;
  uint min_points;  // PCA: fewest mesh-connected window points for a normal (>= 3)
};

// Kernel "planarity" (kernels/planarity_element.hpp). 32 bytes. Planes are a float buffer of
// 4 per segment (nx, ny, nz, d), segment k (label k >= 1) at index k - 1.
#define DUALMAP_PLANE_PASS_DISTANCE 1u  // Cupec (2): |n_j^T p_i - d_j| <= sigma_p
#define DUALMAP_PLANE_PASS_NORMAL 2u    // Cupec (3): ||n_i - n_j|| <= sigma_n
#define DUALMAP_CLASS_NO_RETURN 0u
#define DUALMAP_CLASS_NON_PLANAR 1u
#define DUALMAP_CLASS_PLANAR 2u
struct PlanarityParamsGpu {
  uint rows;
  uint cols;
  uint plane_count;  // K: labels 1..K have planes
  uint use_normal;   // 1: a plane must pass (2) and (3); 0: (2) only (ExpandSegment)
  float sigma_p;     // metres
  float sigma_n;     // norm of the difference of unit normals (0..2)
  float pad0;
  float pad1;
};

// Push constants of shaders/planarity.comp (kernels/vulkan/planarity.cpp): the parameters and
// which entry point runs. 48 bytes.
#define DUALMAP_PLANARITY_OWN_PASS 0u  // out bytes = own_plane_pass_at
#define DUALMAP_PLANARITY_RELABEL 1u   // out labels = label_by_adjacent_planes_at
#define DUALMAP_PLANARITY_CLASSIFY 2u  // out bytes = classify_planar_at
struct PlanarityPushGpu {
  PlanarityParamsGpu p;
  uint mode;  // DUALMAP_PLANARITY_*
  uint pad0;
  uint pad1;
  uint pad2;
};

// Kernel "points" (kernels/points_element.hpp). 16 bytes. Trig tables: 2 floats per row
// (cos, sin of the tilt angle) and 2 per column (cos, sin of the beam angle), filled by the host.
struct PointsParamsGpu {
  uint rows;
  uint cols;
  uint rotating;      // 0: nodding (pitch) unit, 1: rotating (yaw) unit
  float axis_offset;  // metres from the tilt axis to the optical centre
};

// Kernel "octree_keys" (kernels/octree_keys*.hpp): the grid of 2^depth cells per axis, centred
// at the world origin with OctoMap's key convention key = floor(coord / res) + 2^(depth-1).
// Doubles as in liboctomap (GLSL: needs shaderFloat64). max_range < 0: no range limit.
struct OctreeKeyParams {
  double resolution;      // metres per cell
  double inv_resolution;  // 1 / resolution, computed in double (OctoMap's resolution_factor)
  double max_range;       // metres; rays longer are cut to it and give no occupied cell
  uint depth;             // L, 1..16
  uint half_size;         // 2^(L-1): key of the cell whose lower corner is the origin
  uint count;             // number of points / rays
  uint pad0;
};

// Push constants of shaders/octree_keys.comp (the Vulkan twin of kernels/octree_keys*.hpp;
// kernels/vulkan/octree_keys.cpp fills them). 64 bytes; p first keeps its doubles 8-aligned.
#define DUALMAP_OCTREE_POINT_CODES 0u  // codes[i] = point_code(points[i])
#define DUALMAP_OCTREE_RAY_COUNT 1u    // counts[i], codes[i] (occupied), flags[i] of ray i
#define DUALMAP_OCTREE_RAY_WRITE 2u    // cells[offsets[i] ..) = crossed cells of ray i
struct OctreeKeysPush {
  OctreeKeyParams p;
  uint mode;            // DUALMAP_OCTREE_*
  uint per_ray_origin;  // 1: origins buffer holds 3 floats per ray; 0: origin_x/y/z for all
  float origin_x;
  float origin_y;
  float origin_z;
  uint pad1;
};

#ifdef __cplusplus
}  // namespace dualmap::gpu
#endif
#endif
