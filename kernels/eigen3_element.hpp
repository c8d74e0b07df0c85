#pragma once
// Closed-form eigen-decomposition of a symmetric 3x3 matrix (the trigonometric method:
// O. K. Smith, "Eigenvalues of a symmetric 3x3 matrix", CACM 4(4) 1961), written once in the
// C++ subset that GLSL mirrors. Used by the PCA normals (kernels/normals_element.hpp).
#include "kernels/glsl_compat.hpp"

namespace dualmap::gpu {

/// Symmetric matrix [[a00 a01 a02] [a01 a11 a12] [a02 a12 a22]].
struct Sym3 {
  float a00, a01, a02, a11, a12, a22;
};

/// Eigenvalues of m in ascending order (x <= y <= z). Smith's method: with q = trace/3 and
/// p = sqrt(tr((m - qI)^2) / 6), B = (m - qI)/p has eigenvalues 2 cos(phi + 2 pi k / 3) where
/// phi = acos(det(B) / 2) / 3 (acos_accurate, cos_sin_third: kernels/glsl_compat.hpp). A multiple of the identity returns (q, q, q).
inline vec3 sym3_eigenvalues(Sym3 m) {
  const float q = (m.a00 + m.a11 + m.a22) / 3.0f;
  const float b00 = m.a00 - q, b11 = m.a11 - q, b22 = m.a22 - q;
  const float off = m.a01 * m.a01 + m.a02 * m.a02 + m.a12 * m.a12;
  const float p2 = b00 * b00 + b11 * b11 + b22 * b22 + 2.0f * off;
  if (!(p2 > 0.0f)) return {q, q, q};
  const float p = std::sqrt(p2 / 6.0f);
  const float det = b00 * (b11 * b22 - m.a12 * m.a12) - m.a01 * (m.a01 * b22 - m.a12 * m.a02) +
                    m.a02 * (m.a01 * m.a12 - b11 * m.a02);
  float r = det / (2.0f * p * p * p);
  r = r < -1.0f ? -1.0f : (r > 1.0f ? 1.0f : r);  // clamp (r is finite); GLSL: the same
  const float phi = acos_accurate(r) / 3.0f;
  // cos(phi) and cos(phi + 2 pi / 3) = -cos(phi) / 2 - sin(phi) sqrt(3) / 2 (both terms of
  // one sign: no cancellation), from one polynomial pair on phi in [0, pi / 3].
  float c, s;
  cos_sin_third(phi, c, s);
  const float l_max = q + 2.0f * p * c;
  const float l_min = q + 2.0f * p * (-0.5f * c - 0.8660254037844386f * s);
  const float l_mid = 3.0f * q - l_max - l_min;
  const float mid_lo = l_mid > l_min ? l_mid : l_min;
  return {l_min, mid_lo < l_max ? mid_lo : l_max, l_max};
}

/// Unit eigenvector of m for eigenvalue `lambda`: the longest cross product of two rows of
/// m - lambda I (each is orthogonal to the row space). Returns (0,0,0) when all cross products
/// vanish (lambda has multiplicity >= 2, or m - lambda I is zero): no unique direction.
inline vec3 sym3_eigenvector(Sym3 m, float lambda) {
  const vec3 r0 = {m.a00 - lambda, m.a01, m.a02};
  const vec3 r1 = {m.a01, m.a11 - lambda, m.a12};
  const vec3 r2 = {m.a02, m.a12, m.a22 - lambda};
  const vec3 c01 = cross(r0, r1), c02 = cross(r0, r2), c12 = cross(r1, r2);
  const float d01 = dot(c01, c01), d02 = dot(c02, c02), d12 = dot(c12, c12);
  vec3 best = c01;
  float dbest = d01;
  if (d02 > dbest) {
    best = c02;
    dbest = d02;
  }
  if (d12 > dbest) {
    best = c12;
    dbest = d12;
  }
  if (!(dbest > 0.0f)) return {0.0f, 0.0f, 0.0f};
  return best * (1.0f / std::sqrt(dbest));
}

}  // namespace dualmap::gpu
