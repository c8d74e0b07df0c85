// GLSL twin of kernels/eigen3_element.hpp: closed-form eigen-decomposition of a symmetric 3x3
// matrix (O. K. Smith, CACM 4(4) 1961), line by line. Needs glsl_compat.glsl.
#ifndef DUALMAP_EIGEN3
#define DUALMAP_EIGEN3

struct Sym3 {
  float a00, a01, a02, a11, a12, a22;
};

// Eigenvalues in ascending order (x <= y <= z).
vec3 sym3_eigenvalues(Sym3 m) {
  precise float q = (m.a00 + m.a11 + m.a22) / 3.0;
  precise float b00 = m.a00 - q, b11 = m.a11 - q, b22 = m.a22 - q;
  precise float off = m.a01 * m.a01 + m.a02 * m.a02 + m.a12 * m.a12;
  precise float p2 = b00 * b00 + b11 * b11 + b22 * b22 + 2.0 * off;
  if (!(p2 > 0.0)) return vec3(q, q, q);
  precise float p = sqrt(p2 / 6.0);
  precise float det = b00 * (b11 * b22 - m.a12 * m.a12) - m.a01 * (m.a01 * b22 - m.a12 * m.a02) +
                      m.a02 * (m.a01 * m.a12 - b11 * m.a02);
  precise float r = det / (2.0 * p * p * p);
  r = r < -1.0 ? -1.0 : (r > 1.0 ? 1.0 : r);
  precise float phi = acos_accurate(r) / 3.0;  // glsl_compat.glsl
  precise float c, s;
  cos_sin_third(phi, c, s);
  precise float l_max = q + 2.0 * p * c;
  precise float l_min = q + 2.0 * p * (-0.5 * c - 0.8660254037844386 * s);
  precise float l_mid = 3.0 * q - l_max - l_min;
  const float mid_lo = l_mid > l_min ? l_mid : l_min;
  return vec3(l_min, mid_lo < l_max ? mid_lo : l_max, l_max);
}

// Unit eigenvector for eigenvalue lambda: the longest cross product of two rows of m - lambda I;
// (0,0,0) when all vanish.
vec3 sym3_eigenvector(Sym3 m, float lambda) {
  precise vec3 r0 = vec3(m.a00 - lambda, m.a01, m.a02);
  precise vec3 r1 = vec3(m.a01, m.a11 - lambda, m.a12);
  precise vec3 r2 = vec3(m.a02, m.a12, m.a22 - lambda);
  precise vec3 c01 = cross3(r0, r1), c02 = cross3(r0, r2), c12 = cross3(r1, r2);
  precise float d01 = dot3(c01, c01), d02 = dot3(c02, c02), d12 = dot3(c12, c12);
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
  if (!(dbest > 0.0)) return vec3(0.0, 0.0, 0.0);
  precise vec3 v = best * (1.0 / sqrt(dbest));
  return v;
}

#endif
