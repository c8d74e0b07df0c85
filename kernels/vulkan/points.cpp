// Vulkan branch of kernel "points" (kernels/points.cpp): shaders/points.comp.
#include "host/core/scan.hpp"
#include "kernels/vulkan/dispatch.hpp"
#include "kernels/vulkan/kernels.hpp"

namespace dualmap::vulkan {

std::vector<float> points_from_ranges(const Scan& scan, const std::vector<float>& row_trig,
                                      const std::vector<float>& col_trig,
                                      const gpu::PointsParamsGpu& prm) {
  std::vector<float> xyz(3 * scan.size());
  const Binding buffers[] = {input(scan.range), input(row_trig), input(col_trig), output(xyz)};
  dispatch("points", buffers, &prm, sizeof prm, scan.size());
  return xyz;
}

}  // namespace dualmap::vulkan
