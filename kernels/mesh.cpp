// Kernel "mesh": host entry point; the per-cell work is in kernels/mesh_element.hpp.
#include "kernels/mesh.hpp"

#include <cmath>

#include "kernels/grid_loop.hpp"
#include "kernels/kernel_checks.hpp"
#if DUALMAP_HAVE_VULKAN
#include "kernels/vulkan/kernels.hpp"
#endif
#include "kernels/mesh_rows.hpp"

namespace dualmap {

size_t Mesh::triangle_count() const {
  size_t n = 0;
  for (uint8_t f : tri) n += (f & kTriUpper ? 1 : 0) + (f & kTriLower ? 1 : 0);
  return n;
}

Eigen::Vector3f sensor_origin(const Scan& /*scan*/) { return Eigen::Vector3f::Zero(); }

gpu::MeshParamsGpu mesh_params_gpu(const Scan& scan, const MeshParams& params) {
  gpu::MeshParamsGpu p{};
  p.rows = static_cast<gpu::uint>(scan.rows);
  p.cols = static_cast<gpu::uint>(scan.cols);
  const Eigen::Vector3f o = sensor_origin(scan);
  p.origin_x = o.x();
  p.origin_y = o.y();
  p.origin_z = o.z();
  p.max_edge = params.max_edge;
  p.max_edge_rel = params.max_edge_rel;
  p.min_cos_view = params.min_cos_view;
  return p;
}

void check_mesh_inputs(const Scan& scan, const MeshParams& params) {
  detail::check_scan_xyz(scan);
  if (!(params.max_edge >= 0.0f) || !(params.max_edge_rel >= 0.0f) ||
      !std::isfinite(params.max_edge) || !std::isfinite(params.max_edge_rel) ||
      !(params.min_cos_view >= 0.0f && params.min_cos_view <= 1.0f))
    throw Error("mesh", "parameters need max_edge >= 0, max_edge_rel >= 0, 0 <= min_cos_view <= 1");
}

Mesh build_mesh(const Exec& exec, const Scan& scan, const MeshParams& params) {
  check_mesh_inputs(scan, params);
#if DUALMAP_HAVE_VULKAN
  if (exec.backend == Backend::Vulkan)
    return vulkan::build_mesh(scan, mesh_params_gpu(scan, params));
#endif
  detail::check_cpu_backend(exec, "mesh");
  Mesh mesh;
  mesh.rows = scan.rows;
  mesh.cols = scan.cols;
  mesh.tri.resize(scan.size());
  mesh.nbr.resize(scan.size());
  detail::RowKernelArgs a = detail::row_kernel_args(scan, mesh_params_gpu(scan, params));
  a.tri = mesh.tri.data();
  a.nbr = mesh.nbr.data();
  detail::for_each_row_block(exec, scan.rows, scan.cols, [&](int r0, int r1) {
    detail::run_row_block(detail::RowMode::Mesh, a, r0, r1);
  });
  return mesh;
}

}  // namespace dualmap
