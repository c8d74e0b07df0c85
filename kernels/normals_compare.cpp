// Comparing the normals of two back-ends; see kernels/normals_compare.hpp.
#include "kernels/normals_compare.hpp"

#include <cmath>
#include <cstdio>

#include "host/core/scan.hpp"

namespace dualmap {

float grazing_bound(float tol) { return 2.0f * std::sqrt(3.0f) * tol; }

namespace {

std::string describe(const char* what, size_t i, float got, float ref, float tol) {
  char buf[200];
  std::snprintf(buf, sizeof buf, "%s[%zu]: %.9g != serial %.9g (tolerance %g)", what, i, got, ref,
                tol);
  return buf;
}

}  // namespace

NormalsAgreement compare_normals(const Scan& scan, const Normals& ref, const Normals& got,
                                 float tol) {
  NormalsAgreement a;
  const size_t n = scan.size();
  if (ref.n.size() != 3 * n || got.n.size() != 3 * n || ref.planarity.size() != n ||
      got.planarity.size() != n) {
    a.mismatch = "normals do not have the scan's size";
    return a;
  }
  const Eigen::Vector3f origin = sensor_origin(scan);
  const float bound = grazing_bound(tol);
  for (size_t i = 0; i < n; ++i) {
    const float* r = &ref.n[3 * i];
    const float* g = &got.n[3 * i];
    bool nan_differs = false;
    for (int k = 0; k < 3; ++k)
      if (std::isnan(r[k]) != std::isnan(g[k])) {
        if (a.mismatch.empty()) a.mismatch = describe("n", 3 * i + k, g[k], r[k], tol);
        nan_differs = true;
        break;
      }
    if (nan_differs || std::isnan(r[0])) continue;
    float d_same = 0.0f, d_flip = 0.0f;
    for (int k = 0; k < 3; ++k) {
      d_same = std::fmax(d_same, std::fabs(g[k] - r[k]));
      d_flip = std::fmax(d_flip, std::fabs(g[k] + r[k]));
    }
    float d = d_same;
    if (d_flip < d_same) {
      // Opposite orientation: allowed only at a grazing vertex (measured on the reference).
      const Eigen::Vector3f view = origin - scan.point(i);
      const float len = view.norm();
      const float cos_view = len > 0.0f ? (r[0] * view.x() + r[1] * view.y() + r[2] * view.z()) / len
                                        : 0.0f;
      if (std::fabs(cos_view) <= bound) {
        d = d_flip;
        ++a.sign_free;
      }
    }
    a.max_diff = std::fmax(a.max_diff, d);
    if (!(d <= tol) && a.mismatch.empty()) {
      for (int k = 0; k < 3; ++k)
        if (!(std::fabs(g[k] - r[k]) <= tol)) {
          a.mismatch = describe("n", 3 * i + k, g[k], r[k], tol);
          break;
        }
    }
  }
  for (size_t i = 0; i < n; ++i) {
    const float r = ref.planarity[i], g = got.planarity[i];
    if (std::isnan(r) != std::isnan(g)) {
      if (a.mismatch.empty()) a.mismatch = describe("planarity", i, g, r, tol);
      continue;
    }
    if (std::isnan(r)) continue;
    a.max_diff = std::fmax(a.max_diff, std::fabs(g - r));
    if (!(std::fabs(g - r) <= tol) && a.mismatch.empty())
      a.mismatch = describe("planarity", i, g, r, tol);
  }
  return a;
}

}  // namespace dualmap
