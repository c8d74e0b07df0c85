#pragma once
// The per-element reference of the normals kernels: gpu::normal_at (the function the GLSL twin
// mirrors) at every vertex, in plain loops. The row loops and back-ends are compared with it.
#include "host/core/scan.hpp"
#include "kernels/mesh.hpp"
#include "kernels/normals.hpp"
#include "kernels/normals_element.hpp"

namespace dualmap {

inline Normals element_reference_normals(const Scan& scan, const Mesh& mesh,
                                         const NormalParams& np) {
  const gpu::NormalParamsGpu prm = normal_params_gpu(scan, np);
  Normals ref;
  ref.n.resize(3 * scan.size());
  ref.planarity.resize(scan.size());
  for (int r = 0; r < scan.rows; ++r)
    for (int c = 0; c < scan.cols; ++c) {
      const size_t i = size_t(r) * scan.cols + c;
      gpu::vec3 n;
      gpu::normal_at(scan.xyz.data(), mesh.tri.data(), mesh.nbr.data(), r, c, prm, n,
                     ref.planarity[i]);
      gpu::store_point(ref.n.data(), gpu::uint(i), n);
    }
  return ref;
}

}  // namespace dualmap
