// Vulkan branch of kernel "planarity" (kernels/planarity.cpp): shaders/planarity.comp in its
// three modes (DUALMAP_PLANARITY_*).
#include "host/core/scan.hpp"
#include "kernels/vulkan/dispatch.hpp"
#include "kernels/vulkan/kernels.hpp"

namespace dualmap::vulkan {
namespace {

constexpr Binding kUnused{nullptr, 0, Access::In};

Binding in_floats(const float* p, size_t count) {
  return {const_cast<float*>(p), count * sizeof(float), Access::In};
}

}  // namespace

std::vector<uint8_t> planarity_bytes(uint32_t mode, const Scan& scan, const float* normals,
                                     const std::vector<int32_t>& label,
                                     const std::vector<float>& planes,
                                     const gpu::PlanarityParamsGpu& prm) {
  std::vector<uint8_t> out(scan.size(), 0);
  gpu::PlanarityPushGpu push{};
  push.p = prm;
  push.mode = mode;
  const Binding buffers[] = {input(scan.xyz), in_floats(normals, 3 * scan.size()), input(label),
                             input(planes), kUnused, output(out), kUnused};
  // One invocation per 4 vertices: the shader writes the bytes as packed uints.
  dispatch("planarity", buffers, &push, sizeof push, (scan.size() + 3) / 4, push.mode);
  return out;
}

std::vector<int32_t> label_by_adjacent_planes(const Scan& scan, const Mesh& mesh,
                                              const float* normals,
                                              const std::vector<int32_t>& label,
                                              const std::vector<float>& planes,
                                              const gpu::PlanarityParamsGpu& prm) {
  std::vector<int32_t> out(scan.size(), 0);
  gpu::PlanarityPushGpu push{};
  push.p = prm;
  push.mode = DUALMAP_PLANARITY_RELABEL;
  const Binding buffers[] = {input(scan.xyz), in_floats(normals, 3 * scan.size()), input(label),
                             input(planes), input(mesh.nbr), kUnused, output(out)};
  dispatch("planarity", buffers, &push, sizeof push, scan.size(), push.mode);
  return out;
}

}  // namespace dualmap::vulkan
