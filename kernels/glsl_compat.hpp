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
/// The largest finite float (GLSL: the same literal in shaders/glsl_compat.glsl).
inline constexpr float kFloatMax = 3.40282347e+38f;

/// asin on |x| <= 0.5: the classic odd minimax polynomial x + x^3 P(x^2) (coefficients of
/// S. L. Moshier's Cephes asinf). The same in shaders/glsl_compat.glsl.
inline float asin_half(float x) {
  const float z = x * x;
  return ((((4.2163199048e-2f * z + 2.4181311049e-2f) * z + 4.5470025998e-2f) * z +
           7.4953002686e-2f) * z + 1.6666752422e-1f) * z * x + x;
}
/// acos on [-1, 1] within 1 ulp of glibc's acosf (Cephes' reduction to asin_half), written
/// out so that C++ and GLSL compute the same expression (GLSL's built-in acos may be off by
/// 1.6e-4 rad on lavapipe) and the PCA row loop can evaluate it in lanes.
inline float acos_accurate(float x) {
  if (x < -0.5f) return 3.14159265358979f - 2.0f * asin_half(std::sqrt(0.5f * (1.0f + x)));
  if (x > 0.5f) return 2.0f * asin_half(std::sqrt(0.5f * (1.0f - x)));
  return 1.5707963267948966f - asin_half(x);
}
/// cos x and sin x for x in [0, pi/3] (a little outside is fine): their Taylor polynomials to
/// x^10 and x^11, whose first omitted terms stay below 4e-9 there, under float's resolution.
/// The same in shaders/glsl_compat.glsl.
inline void cos_sin_third(float x, float& c, float& s) {
  const float z = x * x;
  c = ((((-2.7557319224e-7f * z + 2.4801587302e-5f) * z - 1.3888888889e-3f) * z +
        4.1666666667e-2f) * z - 0.5f) * z + 1.0f;
  s = (((((-2.5052108385e-8f * z + 2.7557319224e-6f) * z - 1.9841269841e-4f) * z +
         8.3333333333e-3f) * z - 1.6666666667e-1f) * z) * x + x;
}

/// Point i of an xyz buffer (3 floats per point). GLSL: vec3(xyz[3*i], xyz[3*i+1], xyz[3*i+2]).
inline vec3 load_point(const float* xyz, uint i) { return {xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]}; }
inline void store_point(float* xyz, uint i, vec3 p) {
  xyz[3 * i] = p.x;
  xyz[3 * i + 1] = p.y;
  xyz[3 * i + 2] = p.z;
}

}  // namespace dualmap::gpu
