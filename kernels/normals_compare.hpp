#pragma once
// Comparing the normals of two back-ends (tests, `dualmap bench`, bench/kernels_bench.cpp).
//
// The orientation rule (toward the sensor: dot(n, origin - p) >= 0, normals_element.hpp) is a
// sign decision, and at a vertex whose normal is almost perpendicular to its viewing ray the
// decision follows float rounding: when two back-ends' unoriented normals differ by at most
// tol per component (|difference| <= sqrt(3) tol), their orientations can differ only where
// |n . unit(origin - p)| <= sqrt(3) tol. Such grazing vertices are compared up to sign; every
// other vertex, and every planarity value, must agree within tol. There is no tie rule that
// avoids this (a choice of sign on the sphere that is odd under n -> -n is discontinuous
// somewhere), so the comparison states it instead.
#include <cstddef>
#include <string>

#include "kernels/normals.hpp"

namespace dualmap {

/// What the Vulkan back-end's normals and planarity may differ from Serial's by, per component
/// (GLSL sqrt / division / acos / cos round differently from the C++ ones). Measured maximum
/// and margin: docs/kernels.md ("Cross-back-end tolerance").
inline constexpr float kGpuNormalTol = 5e-4f;

/// |n . unit(origin - p)| below which the normals of two back-ends that differ by at most tol
/// per component may legitimately have opposite orientations: 2 sqrt(3) tol (the bound above,
/// with a factor 2 for the rounding of the dot product itself).
float grazing_bound(float tol);

struct NormalsAgreement {
  float max_diff = 0.0f;  ///< largest |difference| of a normal component (after the sign rule)
                          ///< or a planarity value, over all vertices where both are finite
                          ///< (also past the first mismatch)
  size_t sign_free = 0;   ///< grazing vertices whose normals agree only up to sign
  std::string mismatch;   ///< "" when everything agrees within tol, else the first difference
};

/// Compares `got` with the reference `ref` (both computed for `scan`, sensor at
/// sensor_origin(scan)): same NaN pattern, every component within tol, normals of grazing
/// vertices (grazing_bound(tol), measured on ref) compared up to sign. Sizes must match the
/// scan (else mismatch says so).
NormalsAgreement compare_normals(const Scan& scan, const Normals& ref, const Normals& got,
                                 float tol);

}  // namespace dualmap
