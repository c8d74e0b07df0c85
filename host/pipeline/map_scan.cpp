#include "host/pipeline/map_scan.hpp"

#include "host/core/scan.hpp"
#include "host/dualmap/truth_segmentation.hpp"
#include "kernels/mesh.hpp"
#include "kernels/normals.hpp"

namespace dualmap {

const SegmentMethod& truth_method() {
  static const SegmentMethod m{
      "truth", "the scan's own labels (simulated ground truth)",
      [](const Exec&, const Scan& scan, const Mesh&, const Normals&, const SegmentOptions&) {
        return segmentation_from_labels(scan);
      },
      false};
  return m;
}

const SegmentMethod& find_map_method(const std::string& name) {
  return name == "truth" ? truth_method() : find_segment_method(name);
}

void check_map_method(const std::string& method) { find_map_method(method); }

Segmentation segment_for_map(const Exec& exec, const Scan& scan, const SegmentMethod& method,
                             const SegmentOptions& options) {
  if (&method == &truth_method()) return segmentation_from_labels(scan);  // needs no mesh
  const Mesh mesh = build_mesh(exec, scan);
  const Normals normals = estimate_normals(exec, scan, mesh);
  return method.run(exec, scan, mesh, normals, options);
}

Segmentation segment_for_map(const Exec& exec, const Scan& scan, const std::string& method,
                             const SegmentOptions& options) {
  return segment_for_map(exec, scan, find_map_method(method), options);
}

const std::vector<std::string>& dual_map_files() {
  static const std::vector<std::string> files = {"map.bt", "planes.ply", "voxels.ply", "map.json",
                                                 "map.png"};
  return files;
}

}  // namespace dualmap
