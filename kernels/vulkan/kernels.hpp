#pragma once
// The Vulkan branch of each kernel: what kernels/<name>.cpp calls for Backend::Vulkan, after
// its argument checks. Each binds the kernel's buffers and dispatches its GLSL twin
// (shaders/<name>.comp) through kernels/vulkan/dispatch.hpp. All throw dualmap::Error
// ("vulkan", ...) when there is no device. Only built with DUALMAP_HAVE_VULKAN.
#include "kernels/mesh.hpp"
#include "kernels/normals.hpp"
#include "kernels/octree_keys.hpp"
#include "kernels/planarity.hpp"

namespace dualmap {
struct Scan;
}

namespace dualmap::vulkan {

/// build_mesh on the device: shaders/mesh.comp (cell flags) then shaders/mesh_nbr.comp
/// (neighbour bits) in one submission.
Mesh build_mesh(const Scan& scan, const gpu::MeshParamsGpu& prm);

/// estimate_normals on the device: shaders/normals.comp (both methods).
Normals estimate_normals(const Scan& scan, const Mesh& mesh, const gpu::NormalParamsGpu& prm);

/// points_from_ranges on the device: shaders/points.comp with the host's trig tables.
std::vector<float> points_from_ranges(const Scan& scan, const std::vector<float>& row_trig,
                                      const std::vector<float>& col_trig,
                                      const gpu::PointsParamsGpu& prm);

/// own_plane_pass (mode DUALMAP_PLANARITY_OWN_PASS) or classify_planar
/// (DUALMAP_PLANARITY_CLASSIFY) on the device: shaders/planarity.comp. normals: 3 per vertex.
std::vector<uint8_t> planarity_bytes(uint32_t mode, const Scan& scan, const float* normals,
                                     const std::vector<int32_t>& label,
                                     const std::vector<float>& planes,
                                     const gpu::PlanarityParamsGpu& prm);

/// label_by_adjacent_planes on the device: shaders/planarity.comp.
std::vector<int32_t> label_by_adjacent_planes(const Scan& scan, const Mesh& mesh,
                                              const float* normals,
                                              const std::vector<int32_t>& label,
                                              const std::vector<float>& planes,
                                              const gpu::PlanarityParamsGpu& prm);

/// point_keys on the device: codes[i] of the n points xyz (shaders/octree_keys.comp).
void point_codes(const octree_keys::OctreeKeyParams& p, const float* xyz, size_t n,
                 uint64_t* codes);

/// ray_cells_compacted on the device: count pass, exclusive scan on the host (TBB with
/// `threads`), write pass.
std::vector<uint64_t> ray_cells_compacted(const octree_keys::OctreeKeyParams& p, const Rays& rays,
                                          int threads, std::vector<uint64_t>* offsets);

/// Most crossed cells one write-pass dispatch of ray_cells_compacted / ray_keys produces;
/// 0 (the default): as many as the device's maxStorageBufferRange holds. Tests lower it.
extern size_t g_ray_chunk_cells;

/// ray_keys on the device: every ray's crossed cells (as ray_cells_compacted) and end cell on
/// the device, then sort + unique + "occupied wins" on the host (TBB with `threads`).
RayKeys ray_keys(const octree_keys::OctreeKeyParams& p, const Rays& rays, int threads);

}  // namespace dualmap::vulkan
