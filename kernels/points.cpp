// Kernel "points": host entry points; the per-point work is in kernels/points_element.hpp.
#include "kernels/points.hpp"

#include <cmath>

#include "kernels/grid_loop.hpp"
#include "kernels/kernel_checks.hpp"
#include "kernels/points_element.hpp"
#if DUALMAP_HAVE_VULKAN
#include "kernels/vulkan/kernels.hpp"
#endif

namespace dualmap {
namespace {

/// (cos a, sin a) per angle, computed in double and rounded once to float, so every back-end
/// (GLSL included, which reads the table) sees the same values.
std::vector<float> trig_table(const std::vector<float>& angles) {
  std::vector<float> t(2 * angles.size());
  for (size_t i = 0; i < angles.size(); ++i) {
    t[2 * i] = static_cast<float>(std::cos(static_cast<double>(angles[i])));
    t[2 * i + 1] = static_cast<float>(std::sin(static_cast<double>(angles[i])));
  }
  return t;
}

}  // namespace

bool has_range_geometry(const Scan& scan) {
  return scan.beams.known() && scan.range.size() == scan.size() &&
         scan.beams.beam_angle.size() == static_cast<size_t>(scan.cols) &&
         scan.beams.tilt_angle.size() == static_cast<size_t>(scan.rows);
}

gpu::PointsParamsGpu points_params_gpu(const Scan& scan) {
  gpu::PointsParamsGpu p{};
  p.rows = static_cast<gpu::uint>(scan.rows);
  p.cols = static_cast<gpu::uint>(scan.cols);
  p.rotating = scan.beams.rotating ? 1u : 0u;
  p.axis_offset = scan.beams.axis_offset;
  return p;
}

std::vector<float> points_from_ranges(const Exec& exec, const Scan& scan) {
  const std::string subject = detail::scan_subject(scan);
  if (scan.rows < 0 || scan.cols < 0) throw Error(subject, "negative grid size");
  if (scan.range.size() != scan.size())
    throw Error(subject, "range has " + std::to_string(scan.range.size()) +
                             " entries, expected " + std::to_string(scan.size()));
  if (scan.beams.beam_angle.size() != static_cast<size_t>(scan.cols) ||
      scan.beams.tilt_angle.size() != static_cast<size_t>(scan.rows))
    throw Error(subject, "beam geometry has " + std::to_string(scan.beams.tilt_angle.size()) +
                             " tilt and " + std::to_string(scan.beams.beam_angle.size()) +
                             " beam angles for a " + std::to_string(scan.rows) + "x" +
                             std::to_string(scan.cols) + " grid");
  if (!std::isfinite(scan.beams.axis_offset))
    throw Error(subject, "beam geometry: axis offset is not finite");
  for (float a : scan.beams.beam_angle)
    if (!std::isfinite(a)) throw Error(subject, "beam geometry: a beam angle is not finite");
  for (float a : scan.beams.tilt_angle)
    if (!std::isfinite(a)) throw Error(subject, "beam geometry: a tilt angle is not finite");
  const std::vector<float> row_trig = trig_table(scan.beams.tilt_angle);
  const std::vector<float> col_trig = trig_table(scan.beams.beam_angle);
  const gpu::PointsParamsGpu prm = points_params_gpu(scan);
#if DUALMAP_HAVE_VULKAN
  if (exec.backend == Backend::Vulkan)
    return vulkan::points_from_ranges(scan, row_trig, col_trig, prm);
#endif
  detail::check_cpu_backend(exec, "points");
  std::vector<float> xyz(3 * scan.size());
  detail::for_each_cell(exec, scan.rows, scan.cols, [&](gpu::uint r, gpu::uint c, size_t i) {
    gpu::store_point(xyz.data(), static_cast<gpu::uint>(i),
                     gpu::point_from_range(scan.range[i], row_trig.data(), col_trig.data(), r,
                                           c, prm));
  });
  return xyz;
}

std::vector<float> scan_points(const Exec& exec, const Scan& scan) {
  if (has_range_geometry(scan)) return points_from_ranges(exec, scan);
  detail::check_scan_xyz(scan);
  return scan.xyz;
}

}  // namespace dualmap
