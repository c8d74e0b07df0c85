#pragma once
// Kernel "octree_keys" (issue 3, kernel 5): integer cell keys of points and of the cells sensor
// rays cross, on a 2^L grid per axis centred at the world origin with liboctomap's convention
// (kernels/octree_keys_element.hpp), as Morton codes. Ray cells are compacted by prefix sum
// (count pass, exclusive scan, write pass) and deduplicated by a parallel radix sort + unique,
// so an octree insertion touches each cell once. Results are identical on every back-end and
// thread count. Backend::Vulkan runs shaders/octree_keys.comp (kernels/vulkan/octree_keys.cpp).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "kernels/backend.hpp"
#include "kernels/octree_keys_element.hpp"

namespace dualmap {

/// The cube of an octree: 2^depth cells of `resolution` metres per axis, centred at the origin
/// (cells [-2^(L-1), 2^(L-1)) * resolution on every axis), as liboctomap's OcTree at depth 16.
struct OctreeGrid {
  double resolution = 0.05;  ///< metres per cell, > 0
  int depth = 16;            ///< L in 1..16

  double side() const;  ///< 2^L * resolution, metres
};

/// Parameter block for the element functions; throws dualmap::Error("octree", ...) for a
/// resolution that is not finite and positive or a depth outside 1..16.
/// max_range < 0: no range limit.
octree_keys::OctreeKeyParams make_key_params(const OctreeGrid& grid, double max_range = -1.0,
                                             size_t count = 0);

/// Morton codes of points: code[i] is the cell of point i, octree_keys::kNoKey when it is not
/// finite (counted in `invalid`) or outside the cube (counted in `outside`, never wrapped).
struct PointKeys {
  std::vector<uint64_t> code;
  size_t outside = 0;
  size_t invalid = 0;
};

/// Keys of n points (xyz: 3 floats per point, metres, in the map frame) on exec's back-end.
PointKeys point_keys(const Exec& exec, const OctreeGrid& grid, const float* xyz, size_t n);

/// point_keys into a caller-owned `out` (its code vector is resized, not reallocated when a
/// previous call had as many points), for insertion loops that run scan after scan. Same
/// results; throws as point_keys does.
void point_keys_into(const Exec& exec, const OctreeGrid& grid, const float* xyz, size_t n,
                     PointKeys& out);

/// Sensor rays: ray i goes from its origin to ends[3i..3i+2] (metres, map frame). origins holds
/// 3 floats per ray, or is null and every ray starts at `origin`.
struct Rays {
  const float* ends = nullptr;
  size_t count = 0;
  const float* origins = nullptr;
  float origin[3] = {0.0f, 0.0f, 0.0f};
};

/// The cells of one scan as octomap::OcTree::insertPointCloud computes them (no bounding box):
/// occupied = end cells of rays not longer than max_range; free = cells the rays cross, minus
/// the occupied ones (OctoMap's "prefer occupied" rule). Both sorted and unique.
struct RayKeys {
  std::vector<uint64_t> free;
  std::vector<uint64_t> occupied;
  size_t rays_outside = 0;   ///< rays with origin or (cut) end outside the cube: no free cells
  size_t ends_outside = 0;   ///< finite end points outside the cube: no occupied cell
  size_t invalid = 0;        ///< rays with a non-finite end, skipped
  size_t crossed = 0;        ///< free cells summed over rays, before deduplication
};

/// All cells of `rays` (max_range < 0: no limit) on exec's back-end; on the CPU back-ends this is
/// ray_keys_bitmap.
RayKeys ray_keys(const Exec& exec, const OctreeGrid& grid, const Rays& rays,
                 double max_range = -1.0);

/// Most cells (1 bit each: 32 MiB) of the bitmap ray_keys marks.
inline constexpr uint64_t kRayBitmapMaxCells = uint64_t{1} << 28;
/// Most cells (1 byte each: 16 MiB) of the byte map ray_keys walks into (vectorized walk); a
/// larger key box is marked in the bitmap, bit by bit.
inline constexpr uint64_t kRayByteMapMaxCells = uint64_t{1} << 24;
/// Most cells (2 MiB) of the bitmap point_cells marks.
inline constexpr uint64_t kPointBitmapMaxCells = uint64_t{1} << 24;

/// ray_keys on a CPU back-end by walking every ray into one bitmap of the key box of all ray
/// segments (kernels/octree_cell_sets.cpp): no per-cell output, no sort of crossed cells. When
/// that box has more than max_cells cells, the bitmap covers a cube of at most max_cells around
/// the mean key, and cells outside it are listed and sorted (same result, slower).
RayKeys ray_keys_bitmap(const Exec& exec, const OctreeGrid& grid, const Rays& rays,
                        double max_range = -1.0, uint64_t max_cells = kRayBitmapMaxCells);

/// ray_keys on a CPU back-end by writing every ray's cells (per-block filter), radix sort and
/// unique: any box size. The reference for ray_keys_bitmap.
RayKeys ray_keys_sorted(const Exec& exec, const OctreeGrid& grid, const Rays& rays,
                        double max_range = -1.0);

/// The crossed cells of every ray, concatenated in ray order (duplicates kept), by count pass +
/// exclusive scan + write pass. offsets (size count+1) receives each ray's first index.
std::vector<uint64_t> ray_cells_compacted(const Exec& exec, const OctreeGrid& grid,
                                          const Rays& rays, double max_range,
                                          std::vector<uint64_t>* offsets = nullptr);

/// The distinct cells of n points (xyz: 3 floats per point, metres, map frame) as sorted unique
/// Morton codes (no kNoKey), with point_keys' outside / invalid counts: the set point_keys +
/// sort_unique gives, by marking a bitmap of the points' key box (at most max_cells cells;
/// points outside it are sorted) on the CPU back-ends, by that sort on Vulkan.
PointKeys point_cells(const Exec& exec, const OctreeGrid& grid, const float* xyz, size_t n,
                      uint64_t max_cells = kPointBitmapMaxCells);

/// Sorts codes ascending and removes duplicates, in parallel (LSD radix sort over the bits that
/// vary, 8 bits per pass, then a prefix-sum compaction). Same result on every back-end.
void sort_unique(const Exec& exec, std::vector<uint64_t>& codes);

/// Exclusive prefix sum of counts in place, returns the total (fixed chunks, combined in order).
uint64_t exclusive_scan(const Exec& exec, std::vector<uint64_t>& counts);

/// Removes from sorted unique `a` every value in sorted unique `b`.
void subtract_sorted(std::vector<uint64_t>& a, const std::vector<uint64_t>& b);

}  // namespace dualmap
