#pragma once
// CPU-only form of the ray walk of kernel "octree_keys": the same cells, in the same order, as
// octree_keys::ray_cells / segment_cells (kernels/octree_keys_element.hpp, OctoMap's
// computeRayKeys), but handed to a visitor as integer keys instead of being written as Morton
// codes, with the DDA state in registers. kernels/octree_cell_sets.cpp marks them in a bitmap.
// Equality with segment_cells is tested (tests/octree_keys_test.cpp).
#include <bit>
#include <cmath>
#include <cstdint>

#include "kernels/octree_keys_element.hpp"

namespace dualmap::octree_keys {

/// One sensor ray prepared as ray_cells does: the segment to walk (origin -> seg_end, cut at
/// max range) and the occupied end cell.
struct RaySegment {
  float seg_end[3];
  uint64_t occupied;  ///< code of the end cell, kNoKey when none
  bool walk;          ///< origin and seg_end inside the cube: the segment has cells to walk
  bool ray_outside, end_outside, invalid;
  uint32_t key_origin[3], key_end[3];  ///< valid when walk
};

/// ray_cells' first half: the range cut, the occupied cell and the keys of the segment ends.
inline RaySegment ray_segment(const OctreeKeyParams& p, const float origin[3], const float end[3]) {
  RaySegment s{};
  s.occupied = kNoKey;
  if (!(std::isfinite(end[0]) && std::isfinite(end[1]) && std::isfinite(end[2]))) {
    s.invalid = true;
    return s;
  }
  const float d[3] = {end[0] - origin[0], end[1] - origin[1], end[2] - origin[2]};
  const float norm_sq = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
  const double norm = std::sqrt(static_cast<double>(norm_sq));
  if (p.max_range < 0.0 || norm <= p.max_range) {
    for (int i = 0; i < 3; ++i) s.seg_end[i] = end[i];
    s.occupied = point_code(p, end);
    s.end_outside = s.occupied == kNoKey;
  } else {
    const float len = static_cast<float>(norm);
    const float range = static_cast<float>(p.max_range);
    for (int i = 0; i < 3; ++i) {
      const float unit = norm > 0.0 ? d[i] / len : d[i];
      s.seg_end[i] = origin[i] + unit * range;
    }
  }
  if (!point_to_key(p, origin, s.key_origin) || !point_to_key(p, s.seg_end, s.key_end)) {
    s.ray_outside = true;
    return s;
  }
  s.walk = true;
  return s;
}

/// segment_cells' walk for a prepared segment as a state machine: start() gives the first cell
/// (the origin's), each next() the following one, until it returns false. The arithmetic is
/// segment_cells', with the DDA state in scalars (registers).
struct SegmentWalk {
  int32_t c0, c1, c2;  ///< the current cell
  int32_t e0, e1, e2, s0, s1, s2;
  uint32_t size;
  double t0, t1, t2, d0, d1, d2, len;

  /// False when the segment has no cells (origin and end in one cell); else (c0,c1,c2) is the
  /// origin's cell.
  bool start(const OctreeKeyParams& p, const float origin[3], const RaySegment& s) {
    const uint32_t* ko = s.key_origin;
    const uint32_t* ke = s.key_end;
    if (ko[0] == ke[0] && ko[1] == ke[1] && ko[2] == ke[2]) return false;
    c0 = static_cast<int32_t>(ko[0]);
    c1 = static_cast<int32_t>(ko[1]);
    c2 = static_cast<int32_t>(ko[2]);
    e0 = static_cast<int32_t>(ke[0]);
    e1 = static_cast<int32_t>(ke[1]);
    e2 = static_cast<int32_t>(ke[2]);
    const float* end = s.seg_end;
    float direction[3] = {end[0] - origin[0], end[1] - origin[1], end[2] - origin[2]};
    const float norm_sq = direction[0] * direction[0] + direction[1] * direction[1] +
                          direction[2] * direction[2];
    const float length = static_cast<float>(std::sqrt(static_cast<double>(norm_sq)));
    for (int i = 0; i < 3; ++i) direction[i] /= length;
    len = static_cast<double>(length);
    int step[3];
    double t_max[3], t_delta[3];
    for (int i = 0; i < 3; ++i) {
      step[i] = direction[i] > 0.0f ? 1 : (direction[i] < 0.0f ? -1 : 0);
      if (step[i] != 0) {
        double voxel_border = key_to_coord(p, ko[i]);
        voxel_border += static_cast<float>(step[i] * p.resolution * 0.5);
        t_max[i] =
            (voxel_border - static_cast<double>(origin[i])) / static_cast<double>(direction[i]);
        t_delta[i] = p.resolution / static_cast<double>(std::fabs(direction[i]));
      } else {
        t_max[i] = 1.7976931348623157e308;  // DBL_MAX, as OctoMap
        t_delta[i] = 1.7976931348623157e308;
      }
    }
    s0 = step[0];
    s1 = step[1];
    s2 = step[2];
    t0 = t_max[0];
    t1 = t_max[1];
    t2 = t_max[2];
    d0 = t_delta[0];
    d1 = t_delta[1];
    d2 = t_delta[2];
    size = 2u * p.half_size;
    return true;
  }

  /// One DDA step; false when the walk is over (end cell reached, past the length, or the step
  /// would leave the cube), else (c0,c1,c2) is the next crossed cell.
  bool next() {
    // The choice of segment_cells (ties go to the higher axis), with the step selected without
    // branches: the other axes add 0 (t + 0.0 == t, bit for bit).
    const bool lt01 = t0 < t1, lt02 = t0 < t2, lt12 = t1 < t2;
    const bool m0 = lt01 & lt02;
    const bool m1 = !lt01 & lt12;
    const bool m2 = !(m0 | m1);
    c0 += m0 ? s0 : 0;
    c1 += m1 ? s1 : 0;
    c2 += m2 ? s2 : 0;
    t0 += m0 ? d0 : 0.0;
    t1 += m1 ? d1 : 0.0;
    t2 += m2 ? d2 : 0.0;
    if ((static_cast<uint32_t>(c0) >= size) | (static_cast<uint32_t>(c1) >= size) |
        (static_cast<uint32_t>(c2) >= size))
      return false;  // the step would leave the cube
    if ((c0 == e0) & (c1 == e1) & (c2 == e2)) return false;  // reached the end cell
    double dist = t0 < t1 ? t0 : t1;
    dist = dist < t2 ? dist : t2;
    return !(dist > len);  // past the length: missed the end cell by rounding
  }
};

/// Calls cell(x, y, z) for every cell segment_cells gives for the segment (the end cell
/// excluded), in walk order; returns the count.
template <class Cell>
inline uint32_t walk_segment(const OctreeKeyParams& p, const float origin[3],
                             const RaySegment& s, Cell&& cell) {
  SegmentWalk w;
  if (!w.start(p, origin, s)) return 0;
  uint32_t count = 0;
  do {
    cell(w.c0, w.c1, w.c2);
    ++count;
  } while (w.next());
  return count;
}

}  // namespace dualmap::octree_keys
