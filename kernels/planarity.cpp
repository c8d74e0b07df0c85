// Kernel "planarity": host entry points; per-vertex work in kernels/planarity_element.hpp.
#include "kernels/planarity.hpp"

#include <cmath>
#include <limits>

#include "kernels/grid_loop.hpp"
#include "kernels/kernel_checks.hpp"
#include "kernels/planarity_element.hpp"
#if DUALMAP_HAVE_VULKAN
#include "kernels/vulkan/kernels.hpp"
#endif

namespace dualmap {
namespace {

/// Checks the shared arguments; returns the normals buffer to read (NaN-filled when the
/// normals are empty and only criterion (2) is used).
const float* check_inputs(const Scan& scan, const Normals& normals,
                          const std::vector<int32_t>& label, const std::vector<Plane>& planes,
                          const PlanarityParams& params, std::vector<float>& nan_normals) {
  detail::check_scan_xyz(scan);
  if (!(params.sigma_p >= 0.0f) || !(params.sigma_n >= 0.0f) || !std::isfinite(params.sigma_p))
    throw Error("planarity", "sigma_p and sigma_n must be >= 0");
  if (label.size() != scan.size())
    throw Error(detail::scan_subject(scan), "label has " + std::to_string(label.size()) +
                                                " entries, expected " +
                                                std::to_string(scan.size()));
  for (size_t i = 0; i < label.size(); ++i)
    if (label[i] < 0 || static_cast<size_t>(label[i]) > planes.size())
      throw Error("planarity", "label " + std::to_string(label[i]) + " at vertex " +
                                   std::to_string(i) + " has no plane (" +
                                   std::to_string(planes.size()) + " planes)");
  if (normals.n.empty() && !params.use_normal) {
    nan_normals.assign(3 * scan.size(), std::numeric_limits<float>::quiet_NaN());
    return nan_normals.data();
  }
  if (normals.n.size() != 3 * scan.size())
    throw Error(detail::scan_subject(scan), "normals do not match the scan's grid");
  return normals.n.data();
}

}  // namespace

std::vector<float> planes_to_floats(const std::vector<Plane>& planes) {
  std::vector<float> f(4 * planes.size());
  for (size_t k = 0; k < planes.size(); ++k) {
    for (int j = 0; j < 3; ++j) f[4 * k + j] = static_cast<float>(planes[k].n[j]);
    f[4 * k + 3] = static_cast<float>(planes[k].d);
  }
  return f;
}

gpu::PlanarityParamsGpu planarity_params_gpu(const Scan& scan, size_t plane_count,
                                             const PlanarityParams& params) {
  gpu::PlanarityParamsGpu p{};
  p.rows = static_cast<gpu::uint>(scan.rows);
  p.cols = static_cast<gpu::uint>(scan.cols);
  p.plane_count = static_cast<gpu::uint>(plane_count);
  p.use_normal = params.use_normal ? 1u : 0u;
  p.sigma_p = params.sigma_p;
  p.sigma_n = params.sigma_n;
  return p;
}

namespace {

// The shared body of the per-vertex flag kernels (own_plane_pass, classify_planar): check the
// inputs, then write element(i) for every vertex i on exec's CPU back-end.
template <class Element>
std::vector<uint8_t> per_vertex_flags(const Exec& exec, const Scan& scan, const Normals& normals,
                                      const std::vector<int32_t>& label,
                                      const std::vector<Plane>& planes,
                                      const PlanarityParams& params, uint32_t vulkan_mode,
                                      Element element) {
  std::vector<float> nan_normals;
  const float* n = check_inputs(scan, normals, label, planes, params, nan_normals);
  const std::vector<float> pl = planes_to_floats(planes);
  const gpu::PlanarityParamsGpu prm = planarity_params_gpu(scan, planes.size(), params);
#if DUALMAP_HAVE_VULKAN
  if (exec.backend == Backend::Vulkan)
    return vulkan::planarity_bytes(vulkan_mode, scan, n, label, pl, prm);
#else
  (void)vulkan_mode;
#endif
  detail::check_cpu_backend(exec, "planarity");
  std::vector<uint8_t> out(scan.size(), 0);
  parallel_for(exec, scan.size(), [&](size_t i) {
    out[i] = static_cast<uint8_t>(element(scan.xyz.data(), n, label.data(), pl.data(),
                                          static_cast<gpu::uint>(i), prm));
  });
  return out;
}

}  // namespace

std::vector<uint8_t> own_plane_pass(const Exec& exec, const Scan& scan, const Normals& normals,
                                    const std::vector<int32_t>& label,
                                    const std::vector<Plane>& planes,
                                    const PlanarityParams& params) {
  return per_vertex_flags(exec, scan, normals, label, planes, params, DUALMAP_PLANARITY_OWN_PASS,
                          [](auto... a) { return gpu::own_plane_pass_at(a...); });
}

std::vector<int32_t> label_by_adjacent_planes(const Exec& exec, const Scan& scan,
                                              const Mesh& mesh, const Normals& normals,
                                              const std::vector<int32_t>& label_in,
                                              const std::vector<Plane>& planes,
                                              const PlanarityParams& params) {
  std::vector<float> nan_normals;
  const float* n = check_inputs(scan, normals, label_in, planes, params, nan_normals);
  if (mesh.rows != scan.rows || mesh.cols != scan.cols || mesh.nbr.size() != scan.size())
    throw Error(detail::scan_subject(scan), "mesh does not match the scan's grid");
  const std::vector<float> pl = planes_to_floats(planes);
  const gpu::PlanarityParamsGpu prm = planarity_params_gpu(scan, planes.size(), params);
#if DUALMAP_HAVE_VULKAN
  if (exec.backend == Backend::Vulkan)
    return vulkan::label_by_adjacent_planes(scan, mesh, n, label_in, pl, prm);
#endif
  detail::check_cpu_backend(exec, "planarity");
  std::vector<int32_t> out(scan.size(), 0);
  detail::for_each_cell(exec, scan.rows, scan.cols, [&](gpu::uint r, gpu::uint c, size_t i) {
    out[i] = gpu::label_by_adjacent_planes_at(scan.xyz.data(), n, mesh.nbr.data(),
                                              label_in.data(), pl.data(), r, c, prm);
  });
  return out;
}

std::vector<uint8_t> classify_planar(const Exec& exec, const Scan& scan, const Normals& normals,
                                     const std::vector<int32_t>& label,
                                     const std::vector<Plane>& planes,
                                     const PlanarityParams& params) {
  return per_vertex_flags(exec, scan, normals, label, planes, params, DUALMAP_PLANARITY_CLASSIFY,
                          [](auto... a) { return gpu::classify_planar_at(a...); });
}

}  // namespace dualmap
