#version 450
// Kernel "octree_keys": GLSL twin of kernels/octree_keys_element.hpp (coord_to_key,
// point_to_key, key_to_coord, spread_bits3, morton_encode, point_code, segment_cells,
// ray_cells), line by line, with the same float / double mix as liboctomap. Needs the
// shaderFloat64 and shaderInt64 device features. Three modes (push constant `mode`, also the
// pipeline's DUALMAP_VARIANT, which main() branches on):
//   POINT_CODES: codes[i] = point_code(points[i])
//   RAY_COUNT:   counts[i] = crossed cells of ray i, codes[i] = its occupied cell, flags[i]
//   RAY_WRITE:   cells[offsets[i] .. offsets[i+1]) = the crossed cells of ray i
#extension GL_GOOGLE_include_directive : require
#extension GL_ARB_gpu_shader_int64 : require
#include "shared.h"

layout(local_size_x = DUALMAP_WORKGROUP_SIZE) in;
layout(std430, binding = 0) readonly buffer Ends { float ends[]; };        // 3 per point / ray
layout(std430, binding = 1) readonly buffer Origins { float origins[]; };  // 3 per ray (optional)
layout(std430, binding = 2) writeonly buffer Codes { uint64_t codes[]; };
layout(std430, binding = 3) buffer Offsets { uint64_t offsets[]; };        // counts / offsets
layout(std430, binding = 4) writeonly buffer Cells { uint64_t cells[]; };
layout(std430, binding = 5) writeonly buffer Flags { uint flags[]; };
layout(push_constant) uniform Push { OctreeKeysPush push; };

#include "glsl_compat.glsl"

const uint64_t kNoKey = 0xffffffffffffffffUL;

bool coord_to_key(float coord, out uint key) {
  key = 0u;
  if (!finite1(coord)) return false;  // C++: NaN / inf fail the range test below
  const double scaled = floor(push.p.inv_resolution * double(coord));
  const double half_ = double(push.p.half_size);
  if (!(scaled >= -half_ && scaled < half_)) return false;
  key = uint(int(scaled) + int(push.p.half_size));
  return true;
}

bool point_to_key(vec3 xyz, out uint key[3]) {
  key[0] = 0u;
  key[1] = 0u;
  key[2] = 0u;
  return coord_to_key(xyz.x, key[0]) && coord_to_key(xyz.y, key[1]) && coord_to_key(xyz.z, key[2]);
}

double key_to_coord(uint key) {
  precise double r = (double(int(key) - int(push.p.half_size)) + 0.5LF) * push.p.resolution;
  return r;
}

uint64_t spread_bits3(uint v) {
  uint64_t x = uint64_t(v & 0x1fffffu);
  x = (x | (x << 32)) & 0x1f00000000ffffUL;
  x = (x | (x << 16)) & 0x1f0000ff0000ffUL;
  x = (x | (x << 8)) & 0x100f00f00f00f00fUL;
  x = (x | (x << 4)) & 0x10c30c30c30c30c3UL;
  x = (x | (x << 2)) & 0x1249249249249249UL;
  return x;
}

uint64_t morton_encode(uint key[3]) {
  return spread_bits3(key[0]) | (spread_bits3(key[1]) << 1) | (spread_bits3(key[2]) << 2);
}

uint64_t point_code(vec3 xyz) {
  uint key[3];
  if (!point_to_key(xyz, key)) return kNoKey;
  return morton_encode(key);
}

// Writes the first `capacity` codes to cells[base ..] and returns the total count.
uint segment_cells(vec3 origin, vec3 end_, uint base, uint capacity, out bool outside) {
  uint key_origin[3], key_end[3];
  outside = false;
  if (!point_to_key(origin, key_origin) || !point_to_key(end_, key_end)) {
    outside = true;
    return 0u;
  }
  if (key_origin[0] == key_end[0] && key_origin[1] == key_end[1] && key_origin[2] == key_end[2])
    return 0u;  // same cell
  uint count = 0u;
  if (count < capacity) cells[base + count] = morton_encode(key_origin);
  ++count;

  precise float direction[3] = float[3](end_.x - origin.x, end_.y - origin.y, end_.z - origin.z);
  precise float norm_sq = direction[0] * direction[0] + direction[1] * direction[1] +
                          direction[2] * direction[2];
  precise float length_ = float(sqrt(double(norm_sq)));
  for (int i = 0; i < 3; ++i) direction[i] /= length_;

  const float origin_a[3] = float[3](origin.x, origin.y, origin.z);
  int step_[3];
  precise double t_max[3], t_delta[3];
  int current[3];
  const int size_ = int(2u * push.p.half_size);
  for (int i = 0; i < 3; ++i) {
    current[i] = int(key_origin[i]);
    step_[i] = direction[i] > 0.0 ? 1 : (direction[i] < 0.0 ? -1 : 0);
    if (step_[i] != 0) {
      precise double voxel_border = key_to_coord(key_origin[i]);
      precise double half_step = double(step_[i]) * push.p.resolution * 0.5LF;
      voxel_border += double(float(half_step));
      t_max[i] = (voxel_border - double(origin_a[i])) / double(direction[i]);
      t_delta[i] = push.p.resolution / double(abs(direction[i]));
    } else {
      t_max[i] = 1.7976931348623157e308LF;  // DBL_MAX, as OctoMap
      t_delta[i] = 1.7976931348623157e308LF;
    }
  }
  for (;;) {
    int dim;
    if (t_max[0] < t_max[1]) dim = t_max[0] < t_max[2] ? 0 : 2;
    else dim = t_max[1] < t_max[2] ? 1 : 2;
    current[dim] += step_[dim];
    t_max[dim] += t_delta[dim];
    if (current[dim] < 0 || current[dim] >= size_) break;
    if (uint(current[0]) == key_end[0] && uint(current[1]) == key_end[1] &&
        uint(current[2]) == key_end[2])
      break;  // reached the end cell
    double dist = t_max[0] < t_max[1] ? t_max[0] : t_max[1];
    dist = dist < t_max[2] ? dist : t_max[2];
    if (dist > double(length_)) break;  // missed the end cell by rounding
    const uint key[3] = uint[3](uint(current[0]), uint(current[1]), uint(current[2]));
    if (count < capacity) cells[base + count] = morton_encode(key);
    ++count;
  }
  return count;
}

struct RayOutcome {
  uint free_count;
  uint64_t occupied;
  bool ray_outside;
  bool end_outside;
  bool invalid;
};

RayOutcome ray_cells(vec3 origin, vec3 end_, uint base, uint capacity) {
  RayOutcome r = RayOutcome(0u, kNoKey, false, false, false);
  if (!all_finite(end_)) {
    r.invalid = true;
    return r;
  }
  precise float d[3] = float[3](end_.x - origin.x, end_.y - origin.y, end_.z - origin.z);
  precise float norm_sq = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
  precise double norm = sqrt(double(norm_sq));
  if (push.p.max_range < 0.0LF || norm <= push.p.max_range) {
    r.free_count = segment_cells(origin, end_, base, capacity, r.ray_outside);
    r.occupied = point_code(end_);
    r.end_outside = r.occupied == kNoKey;
  } else {
    precise float cut[3];
    precise float len = float(norm);
    precise float range = float(push.p.max_range);
    const float origin_a[3] = float[3](origin.x, origin.y, origin.z);
    for (int i = 0; i < 3; ++i) {
      precise float unit = norm > 0.0LF ? d[i] / len : d[i];
      cut[i] = origin_a[i] + unit * range;
    }
    r.free_count = segment_cells(origin, vec3(cut[0], cut[1], cut[2]), base, capacity,
                                 r.ray_outside);
  }
  return r;
}

vec3 load3(uint i) { return vec3(ends[3u * i], ends[3u * i + 1u], ends[3u * i + 2u]); }

vec3 ray_origin(uint i) {
  if (push.per_ray_origin != 0u)
    return vec3(origins[3u * i], origins[3u * i + 1u], origins[3u * i + 2u]);
  return vec3(push.origin_x, push.origin_y, push.origin_z);
}

void main() {
  const uint i = DUALMAP_ITEM_INDEX();
  if (i >= push.p.count) return;
  if (DUALMAP_VARIANT == DUALMAP_OCTREE_POINT_CODES) {  // = push.mode
    codes[i] = point_code(load3(i));
  } else if (DUALMAP_VARIANT == DUALMAP_OCTREE_RAY_COUNT) {
    const RayOutcome r = ray_cells(ray_origin(i), load3(i), 0u, 0u);
    offsets[i] = uint64_t(r.free_count);
    codes[i] = r.occupied;
    flags[i] = (r.ray_outside ? 1u : 0u) | (r.end_outside ? 2u : 0u) | (r.invalid ? 4u : 0u);
  } else {
    const uint base = uint(offsets[i]);
    const uint capacity = uint(offsets[i + 1u] - offsets[i]);
    ray_cells(ray_origin(i), load3(i), base, capacity);
  }
}
