#version 450
// Kernel "points": range image -> Cartesian points. GLSL twin of point_from_range in
// kernels/points_element.hpp (line by line); the (cos, sin) tables come from the host.
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(local_size_x = DUALMAP_WORKGROUP_SIZE) in;
layout(std430, binding = 0) readonly buffer Range { float range_m[]; };
layout(std430, binding = 1) readonly buffer RowTrig { float row_trig[]; };  // (cos t, sin t)
layout(std430, binding = 2) readonly buffer ColTrig { float col_trig[]; };  // (cos b, sin b)
layout(std430, binding = 3) writeonly buffer Xyz { float xyz[]; };          // 3 per point
layout(push_constant) uniform Push { PointsParamsGpu prm; };

#include "glsl_compat.glsl"

vec3 point_from_range(float range, uint r, uint c) {
  // finite1 first: the same answer as the C++ comparisons, whatever a driver assumes of NaN.
  if (!finite1(range) || !(range > 0.0) || !(range < 3.0e38))
    return vec3(nan_value(), nan_value(), nan_value());
  const float ct = row_trig[2u * r], st = row_trig[2u * r + 1u];
  const float cb = col_trig[2u * c], sb = col_trig[2u * c + 1u];
  const float h = prm.axis_offset;
  if (prm.rotating != 0u) {
    precise vec3 origin = vec3(ct * h, st * h, 0.0);
    precise vec3 dir = vec3(ct * cb, st * cb, sb);
    precise vec3 p = origin + dir * range;
    return p;
  }
  precise vec3 origin = vec3(-st * h, 0.0, ct * h);
  precise vec3 dir = vec3(ct * cb, sb, st * cb);
  precise vec3 p = origin + dir * range;
  return p;
}

void main() {
  const uint i = DUALMAP_ITEM_INDEX();
  if (i >= prm.rows * prm.cols) return;
  const vec3 p = point_from_range(range_m[i], i / prm.cols, i % prm.cols);
  xyz[3u * i] = p.x;
  xyz[3u * i + 1u] = p.y;
  xyz[3u * i + 2u] = p.z;
}
