#pragma once
// The few GLSL built-ins the kernels' element functions use, in C++, so that an element function
// reads the same in C++ and in its GLSL twin (shaders/<kernel>.comp): vec3 with + - * and
// dot / cross / length / normalize. Every operation is spelled out in a fixed order and the
// project compiles with -ffp-contract=off, so serial, TBB and OpenMP round identically; GLSL
// ports mark these expressions `precise`.
#include <cmath>
#include <cstdint>
#include <limits>

#include "shaders/shared.h"

namespace dualmap::gpu {

struct vec3 {
  float x, y, z;
};

inline vec3 operator+(vec3 a, vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline vec3 operator-(vec3 a, vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline vec3 operator-(vec3 a) { return {-a.x, -a.y, -a.z}; }
inline vec3 operator*(vec3 a, float s) { return {a.x * s, a.y * s, a.z * s}; }
inline float dot(vec3 a, vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline vec3 cross(vec3 a, vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline float length(vec3 a) { return std::sqrt(dot(a, a)); }
/// GLSL: !any(isnan(p)) && !any(isinf(p)).
inline bool all_finite(vec3 p) {
  return std::isfinite(p.x) & std::isfinite(p.y) & std::isfinite(p.z);  // GLSL: &&
}
/// GLSL: bitCount(x). (SWAR count: std::popcount is a library call without -mpopcnt.)
inline int bit_count(uint x) {
  x = x - ((x >> 1u) & 0x55555555u);
  x = (x & 0x33333333u) + ((x >> 2u) & 0x33333333u);
  x = (x + (x >> 4u)) & 0x0f0f0f0fu;
  return int((x * 0x01010101u) >> 24u);
}
/// GLSL: uintBitsToFloat(0x7fc00000u).
inline float nan_value() { return std::numeric_limits<float>::quiet_NaN(); }

/// Point i of an xyz buffer (3 floats per point). GLSL: vec3(xyz[3*i], xyz[3*i+1], xyz[3*i+2]).
inline vec3 load_point(const float* xyz, uint i) { return {xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]}; }
inline void store_point(float* xyz, uint i, vec3 p) {
  xyz[3 * i] = p.x;
  xyz[3 * i + 1] = p.y;
  xyz[3 * i + 2] = p.z;
}

}  // namespace dualmap::gpu
