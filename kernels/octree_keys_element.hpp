#pragma once
// Per-element functions of the kernel "octree_keys", in the subset of C++ that GLSL mirrors
// (plain structs, fixed arrays, no allocation, no exceptions, no Eigen). The loops over points
// and rays are in kernels/octree_keys.cpp; the GLSL twin is shaders/octree_keys.comp.
//
// Key convention = liboctomap's (OcTreeBaseImpl::coordToKeyChecked / keyToCoord / computeRayKeys)
// so that cells, hits and free cells match octomap::OcTree exactly at depth 16:
//   key = (int) floor(inv_resolution * (double) coord) + 2^(L-1),  valid when 0 <= key < 2^L.
// The arithmetic below copies OctoMap's types step by step (float points and directions, double
// voxel borders and ray parameters); it must be compiled with -ffp-contract=off.
#include <cmath>
#include <cstdint>

#include "shaders/shared.h"

namespace dualmap::octree_keys {

using gpu::OctreeKeyParams;

/// Marks "no cell": a point outside the cube or not finite.
inline constexpr uint64_t kNoKey = ~uint64_t{0};

/// Key of one coordinate (metres); false when outside [0, 2^L) or not finite (never wraps).
inline bool coord_to_key(const OctreeKeyParams& p, float coord, uint32_t& key) {
  // floor(s) >= -half <=> s >= -half and floor(s) < half <=> s < half (half is an integer), so
  // the range test needs no floor; inside it, floor is truncation corrected for negatives (the
  // same value as std::floor, without the libm call baseline x86-64 makes for it).
  const double scaled = p.inv_resolution * static_cast<double>(coord);
  const double half = static_cast<double>(p.half_size);
  if (!(scaled >= -half && scaled < half)) return false;  // NaN fails too
  int32_t k = static_cast<int32_t>(scaled);
  k -= static_cast<double>(k) > scaled ? 1 : 0;
  key = static_cast<uint32_t>(k + static_cast<int32_t>(p.half_size));
  return true;
}

/// Keys of a point; false when any axis is outside the cube.
inline bool point_to_key(const OctreeKeyParams& p, const float xyz[3], uint32_t key[3]) {
  return coord_to_key(p, xyz[0], key[0]) && coord_to_key(p, xyz[1], key[1]) &&
         coord_to_key(p, xyz[2], key[2]);
}

/// Centre coordinate of a key along one axis (OctoMap keyToCoord), metres.
inline double key_to_coord(const OctreeKeyParams& p, uint32_t key) {
  return (static_cast<double>(static_cast<int32_t>(key) - static_cast<int32_t>(p.half_size)) +
          0.5) * p.resolution;
}

/// Spreads the low 21 bits of v so that bit b lands on bit 3b.
inline uint64_t spread_bits3(uint32_t v) {
  uint64_t x = v & 0x1fffffu;
  x = (x | (x << 32)) & 0x1f00000000ffffull;
  x = (x | (x << 16)) & 0x1f0000ff0000ffull;
  x = (x | (x << 8)) & 0x100f00f00f00f00full;
  x = (x | (x << 4)) & 0x10c30c30c30c30c3ull;
  x = (x | (x << 2)) & 0x1249249249249249ull;
  return x;
}

/// Inverse of spread_bits3.
inline uint32_t compact_bits3(uint64_t x) {
  x &= 0x1249249249249249ull;
  x = (x | (x >> 2)) & 0x10c30c30c30c30c3ull;
  x = (x | (x >> 4)) & 0x100f00f00f00f00full;
  x = (x | (x >> 8)) & 0x1f0000ff0000ffull;
  x = (x | (x >> 16)) & 0x1f00000000ffffull;
  x = (x | (x >> 32)) & 0x1fffffull;
  return static_cast<uint32_t>(x);
}

/// Bits of the x axis in a Morton code (y: << 1, z: << 2).
inline constexpr uint64_t kMortonAxisMask = 0x1249249249249249ull;

/// Morton code: bit 3b + axis holds bit b of key[axis]. Bits 3b..3b+2 are OctoMap's child index
/// at tree level L-1-b (x -> 1, y -> 2, z -> 4), so sorted codes are in depth-first order.
inline uint64_t morton_encode(const uint32_t key[3]) {
  return spread_bits3(key[0]) | (spread_bits3(key[1]) << 1) | (spread_bits3(key[2]) << 2);
}

inline void morton_decode(uint64_t code, uint32_t key[3]) {
  key[0] = compact_bits3(code);
  key[1] = compact_bits3(code >> 1);
  key[2] = compact_bits3(code >> 2);
}

/// Morton code of a point, kNoKey when outside the cube or not finite.
inline uint64_t point_code(const OctreeKeyParams& p, const float xyz[3]) {
  uint32_t key[3];
  if (!point_to_key(p, xyz, key)) return kNoKey;
  return morton_encode(key);
}

/// Cells a segment origin -> end crosses, excluding the end cell, exactly as OctoMap's
/// computeRayKeys (Amanatides & Woo 3D DDA with OctoMap's float/double mix and its stop rule
/// "ray parameter past the length"). Writes the first `capacity` codes to out (out may be null:
/// count only) and returns the total count. Sets *outside when origin or end is outside the cube
/// (then no cell, as OctoMap). A step that would leave the cube ends the ray (OctoMap would wrap).
inline uint32_t segment_cells(const OctreeKeyParams& p, const float origin[3], const float end[3],
                              uint64_t* out, uint32_t capacity, bool* outside) {
  uint32_t key_origin[3], key_end[3];
  *outside = false;
  if (!point_to_key(p, origin, key_origin) || !point_to_key(p, end, key_end)) {
    *outside = true;
    return 0;
  }
  if (key_origin[0] == key_end[0] && key_origin[1] == key_end[1] && key_origin[2] == key_end[2])
    return 0;  // same cell
  uint32_t count = 0;
  if (count < capacity && out) out[count] = morton_encode(key_origin);
  ++count;

  float direction[3] = {end[0] - origin[0], end[1] - origin[1], end[2] - origin[2]};
  const float norm_sq = direction[0] * direction[0] + direction[1] * direction[1] +
                        direction[2] * direction[2];
  const float length = static_cast<float>(std::sqrt(static_cast<double>(norm_sq)));
  for (int i = 0; i < 3; ++i) direction[i] /= length;

  int step[3];
  double t_max[3], t_delta[3];
  int32_t current[3];
  const int32_t size = static_cast<int32_t>(2u * p.half_size);
  for (int i = 0; i < 3; ++i) {
    current[i] = static_cast<int32_t>(key_origin[i]);
    step[i] = direction[i] > 0.0f ? 1 : (direction[i] < 0.0f ? -1 : 0);
    if (step[i] != 0) {
      double voxel_border = key_to_coord(p, key_origin[i]);
      voxel_border += static_cast<float>(step[i] * p.resolution * 0.5);
      t_max[i] = (voxel_border - static_cast<double>(origin[i])) / static_cast<double>(direction[i]);
      t_delta[i] = p.resolution / static_cast<double>(std::fabs(direction[i]));
    } else {
      t_max[i] = 1.7976931348623157e308;  // DBL_MAX, as OctoMap
      t_delta[i] = 1.7976931348623157e308;
    }
  }
  // The Morton code follows the walk: a +-1 step on one axis is an add / subtract on that
  // axis's interleaved bits (the other bits are masked off, so carries pass through them).
  uint64_t code = morton_encode(key_origin);
  const uint64_t end_code = morton_encode(key_end);
  for (;;) {
    int dim;
    if (t_max[0] < t_max[1]) dim = t_max[0] < t_max[2] ? 0 : 2;
    else dim = t_max[1] < t_max[2] ? 1 : 2;
    current[dim] += step[dim];
    t_max[dim] += t_delta[dim];
    if (current[dim] < 0 || current[dim] >= size) break;
    const uint64_t mask = kMortonAxisMask << dim;
    const uint64_t axis_bits = step[dim] > 0 ? ((code | ~mask) + 1) & mask : ((code & mask) - 1) & mask;
    code = (code & ~mask) | axis_bits;
    if (code == end_code) break;  // reached the end cell
    double dist = t_max[0] < t_max[1] ? t_max[0] : t_max[1];
    dist = dist < t_max[2] ? dist : t_max[2];
    if (dist > static_cast<double>(length)) break;  // missed the end cell by rounding
    if (count < capacity && out) out[count] = code;
    ++count;
  }
  return count;
}

/// What one sensor ray contributes (OctoMap computeUpdate without bounding box).
struct RayOutcome {
  uint32_t free_count;  ///< cells written / to write by segment_cells
  uint64_t occupied;    ///< code of the end cell, kNoKey when none (max-range beam or outside)
  bool ray_outside;     ///< origin or (cut) end outside the cube: no free cells
  bool end_outside;     ///< the measured end point is outside the cube (finite but not inserted)
  bool invalid;         ///< end point not finite: the ray is skipped
};

/// One ray origin -> end: free cells (written like segment_cells) and the occupied end cell.
/// With max_range >= 0 a ray longer than it is cut to origin + unit(end - origin) * max_range
/// and gives free cells only (OctoMap's max-range rule).
inline RayOutcome ray_cells(const OctreeKeyParams& p, const float origin[3], const float end[3],
                            uint64_t* out, uint32_t capacity) {
  RayOutcome r{0, kNoKey, false, false, false};
  if (!(std::isfinite(end[0]) && std::isfinite(end[1]) && std::isfinite(end[2]))) {
    r.invalid = true;
    return r;
  }
  const float d[3] = {end[0] - origin[0], end[1] - origin[1], end[2] - origin[2]};
  const float norm_sq = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
  const double norm = std::sqrt(static_cast<double>(norm_sq));
  if (p.max_range < 0.0 || norm <= p.max_range) {
    r.free_count = segment_cells(p, origin, end, out, capacity, &r.ray_outside);
    r.occupied = point_code(p, end);
    r.end_outside = r.occupied == kNoKey;
  } else {
    float cut[3];
    const float len = static_cast<float>(norm);
    const float range = static_cast<float>(p.max_range);
    for (int i = 0; i < 3; ++i) {
      const float unit = norm > 0.0 ? d[i] / len : d[i];
      cut[i] = origin[i] + unit * range;
    }
    r.free_count = segment_cells(p, origin, cut, out, capacity, &r.ray_outside);
  }
  return r;
}

}  // namespace dualmap::octree_keys
