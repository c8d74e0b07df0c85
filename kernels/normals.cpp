// Kernel "normals": host entry point; the per-vertex work is in kernels/normals_element.hpp.
#include "kernels/normals.hpp"

#include "kernels/grid_loop.hpp"
#include "kernels/huge_pages.hpp"
#include "kernels/kernel_checks.hpp"
#if DUALMAP_HAVE_VULKAN
#include "kernels/vulkan/kernels.hpp"
#endif
#include "kernels/mesh_rows.hpp"
#include "kernels/normals_element.hpp"
#include "kernels/normals_pca_rows.hpp"

namespace dualmap {

gpu::NormalParamsGpu normal_params_gpu(const Scan& scan, const NormalParams& params) {
  gpu::NormalParamsGpu p{};
  p.rows = static_cast<gpu::uint>(scan.rows);
  p.cols = static_cast<gpu::uint>(scan.cols);
  p.method = params.method == NormalMethod::Pca ? DUALMAP_NORMALS_PCA : DUALMAP_NORMALS_TRIANGLE;
  p.window = static_cast<gpu::uint>(params.window);
  const Eigen::Vector3f o = sensor_origin(scan);
  p.origin_x = o.x();
  p.origin_y = o.y();
  p.origin_z = o.z();
  p.min_points = static_cast<gpu::uint>(params.min_points);
  return p;
}

Normals estimate_normals(const Exec& exec, const Scan& scan, const Mesh& mesh,
                         const NormalParams& params) {
  Normals out;
  // Fresh outputs: ask for huge pages (16 faults instead of 8192 for a 1024x2048 scan; on this
  // kind of virtualized machine each 4 KiB fault costs microseconds). No effect on the values.
  if (exec.backend != Backend::Vulkan) {
    reserve_huge(out.n, 3 * scan.size());
    reserve_huge(out.planarity, scan.size());
  }
  estimate_normals_into(exec, scan, mesh, params, out);
  return out;
}

void estimate_normals_into(const Exec& exec, const Scan& scan, const Mesh& mesh,
                           const NormalParams& params, Normals& out) {
  detail::check_scan_xyz(scan);
  if (mesh.rows != scan.rows || mesh.cols != scan.cols || mesh.tri.size() != scan.size() ||
      mesh.nbr.size() != scan.size())
    throw Error(detail::scan_subject(scan), "mesh does not match the scan's grid");
  if (params.window < 3 || params.window > DUALMAP_PCA_MAX_WINDOW || params.window % 2 == 0)
    throw Error("normals", "PCA window must be odd, 3.." +
                               std::to_string(DUALMAP_PCA_MAX_WINDOW) + ", got " +
                               std::to_string(params.window));
  if (params.min_points < 3)
    throw Error("normals", "min_points must be >= 3, got " + std::to_string(params.min_points));
#if DUALMAP_HAVE_VULKAN
  if (exec.backend == Backend::Vulkan) {
    out = vulkan::estimate_normals(scan, mesh, normal_params_gpu(scan, params));
    return;
  }
#endif
  detail::check_cpu_backend(exec, "normals");
  out.n.resize(3 * scan.size());
  out.planarity.resize(scan.size());
  if (params.method == NormalMethod::Triangle) {
    // Row loops: each triangle's weight once per cell (kernels/mesh_rows.hpp).
    detail::RowKernelArgs a = detail::row_kernel_args(scan, mesh_params_gpu(scan, MeshParams{}));
    a.tri = const_cast<uint8_t*>(mesh.tri.data());  // read only in NormalsFromMesh
    a.normal = out.n.data();
    a.planarity = out.planarity.data();
    detail::for_each_row_block(exec, scan.rows, scan.cols, [&](int r0, int r1) {
      detail::run_row_block(detail::RowMode::NormalsFromMesh, a, r0, r1);
    });
    return;
  }
  // Row loops: window moments in lanes, the element function where a window is not full
  // (kernels/normals_pca_rows.hpp; same bits as gpu::normal_at).
  detail::PcaRowArgs a;
  a.xyz = scan.xyz.data();
  a.nbr = mesh.nbr.data();
  a.prm = normal_params_gpu(scan, params);
  a.normal = out.n.data();
  a.planarity = out.planarity.data();
  detail::for_each_row_block(exec, scan.rows, scan.cols, [&](int r0, int r1) {
    detail::run_pca_row_block(a, r0, r1);
  });
}

}  // namespace dualmap

namespace dualmap {

void build_mesh_and_normals(const Exec& exec, const Scan& scan, const MeshParams& params,
                            Mesh& mesh, Normals& normals) {
#if DUALMAP_HAVE_VULKAN
  if (exec.backend == Backend::Vulkan) {
    mesh = build_mesh(exec, scan, params);
    NormalParams np;
    np.method = NormalMethod::Triangle;
    normals = estimate_normals(exec, scan, mesh, np);
    return;
  }
#endif
  check_mesh_inputs(scan, params);
  detail::check_cpu_backend(exec, "mesh");
  mesh.rows = scan.rows;
  mesh.cols = scan.cols;
  mesh.tri.resize(scan.size());
  mesh.nbr.resize(scan.size());
  normals.n.resize(3 * scan.size());
  normals.planarity.resize(scan.size());
  detail::RowKernelArgs a = detail::row_kernel_args(scan, mesh_params_gpu(scan, params));
  a.tri = mesh.tri.data();
  a.nbr = mesh.nbr.data();
  a.normal = normals.n.data();
  a.planarity = normals.planarity.data();
  detail::for_each_row_block(exec, scan.rows, scan.cols, [&](int r0, int r1) {
    detail::run_row_block(detail::RowMode::MeshAndNormals, a, r0, r1);
  });
}

MeshAndNormals build_mesh_and_normals(const Exec& exec, const Scan& scan,
                                      const MeshParams& params) {
  MeshAndNormals out;
  build_mesh_and_normals(exec, scan, params, out.mesh, out.normals);
  return out;
}

}  // namespace dualmap
