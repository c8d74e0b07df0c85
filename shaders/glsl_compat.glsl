// GLSL side of kernels/glsl_compat.hpp: the vector helpers the element functions use, spelled
// out in the same order as the C++ (built-in dot/length may sum in another order or fuse) and
// `precise`, so no multiply-add is contracted. Include after the shader's buffer declarations.
#ifndef DUALMAP_GLSL_COMPAT
#define DUALMAP_GLSL_COMPAT

float dot3(vec3 a, vec3 b) {
  precise float r = a.x * b.x + a.y * b.y + a.z * b.z;
  return r;
}

vec3 cross3(vec3 a, vec3 b) {
  precise vec3 r = vec3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
  return r;
}

float length3(vec3 a) {
  precise float r = sqrt(dot3(a, a));
  return r;
}

// Finite test on the bit pattern (exponent not all ones): immune to any fast-math folding of
// isnan/isinf.
bool finite1(float x) { return (floatBitsToUint(x) & 0x7f800000u) != 0x7f800000u; }
bool all_finite(vec3 p) { return finite1(p.x) && finite1(p.y) && finite1(p.z); }

float nan_value() { return uintBitsToFloat(0x7fc00000u); }
const float kFloatMax = 3.40282347e+38;  // the largest finite float

// asin on |x| <= 0.5: the classic odd minimax polynomial x + x^3 P(x^2) (coefficients of
// S. L. Moshier's Cephes asinf).
float asin_half(float x) {
  precise float z = x * x;
  precise float r = ((((4.2163199048e-2 * z + 2.4181311049e-2) * z + 4.5470025998e-2) * z +
                      7.4953002686e-2) * z + 1.6666752422e-1) * z * x + x;
  return r;
}

// acos within 1 ulp of glibc's acosf on [-1, 1] (measured: tests/vk_layer_test.cpp
// AcosMatchesTheCppLibrary). The built-in acos of lavapipe is off by up to 1.6e-4 rad (Vulkan
// only asks for atan2-like accuracy), which moved PCA normals by 1e-4.
float acos_accurate(float x) {
  precise float r;
  if (x < -0.5) r = 3.14159265358979 - 2.0 * asin_half(sqrt(0.5 * (1.0 + x)));
  else if (x > 0.5) r = 2.0 * asin_half(sqrt(0.5 * (1.0 - x)));
  else r = 1.5707963267948966 - asin_half(x);
  return r;
}

// cos x and sin x for x in [0, pi/3]: Taylor polynomials to x^10 and x^11 (as glsl_compat.hpp).
void cos_sin_third(float x, out float c, out float s) {
  precise float z = x * x;
  precise float cc = ((((-2.7557319224e-7 * z + 2.4801587302e-5) * z - 1.3888888889e-3) * z +
                       4.1666666667e-2) * z - 0.5) * z + 1.0;
  precise float ss = (((((-2.5052108385e-8 * z + 2.7557319224e-6) * z - 1.9841269841e-4) * z +
                         8.3333333333e-3) * z - 1.6666666667e-1) * z) * x + x;
  c = cc;
  s = ss;
}

#endif
