#pragma once
// The per-scan segment pipeline shared by `dualmap segment` and `dualmap batch`:
// scan -> mesh -> normals -> method -> surfel graph (then write_segment_outputs).
#include <string>
#include <utility>
#include <vector>

#include "host/seg/methods.hpp"
#include "host/seg/segmentation.hpp"
#include "host/seg/surfel_graph.hpp"
#include "kernels/backend.hpp"
#include "kernels/mesh.hpp"
#include "kernels/normals.hpp"

namespace dualmap {

struct Scan;

/// Everything the segment pipeline computes for one scan.
struct SegmentScanResult {
  Mesh mesh;
  Normals normals;
  Segmentation seg;
  SurfelGraph graph;
  double mesh_ms = 0.0, normals_ms = 0.0, method_ms = 0.0, graph_ms = 0.0;  ///< wall times
};

/// Runs build_mesh, estimate_normals, `method` and build_surfel_graph on `scan` with `exec`.
/// Throws whatever those throw (dualmap::Error naming the scan for bad input), and
/// Error(scan.source, "empty grid ...") for a scan of 0 points (rows or cols 0).
SegmentScanResult segment_scan(const Exec& exec, const Scan& scan, const SegmentMethod& method,
                               const SegmentOptions& options);

}  // namespace dualmap
