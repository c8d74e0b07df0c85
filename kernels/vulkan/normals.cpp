// Vulkan branch of kernel "normals" (kernels/normals.cpp): shaders/normals.comp.
#include "host/core/scan.hpp"
#include "kernels/vulkan/dispatch.hpp"
#include "kernels/vulkan/kernels.hpp"

namespace dualmap::vulkan {

Normals estimate_normals(const Scan& scan, const Mesh& mesh, const gpu::NormalParamsGpu& prm) {
  Normals out;
  out.n.assign(3 * scan.size(), 0.0f);
  out.planarity.assign(scan.size(), 0.0f);
  const Binding buffers[] = {input(scan.xyz), input(mesh.tri), input(mesh.nbr), output(out.n),
                             output(out.planarity)};
  dispatch("normals", buffers, &prm, sizeof prm, scan.size(), prm.method);
  return out;
}

}  // namespace dualmap::vulkan
