#pragma once
// The per-scan segment pipeline shared by `dualmap segment` and `dualmap batch`:
// scan -> mesh -> normals -> method -> surfel graph, and for methods that simplify, stages 6-7
// of Przybylski & Putz (§4: refinement, planar mesh simplification) -> planes.ply.
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "host/seg/methods.hpp"
#include "host/seg/segmentation.hpp"
#include "host/seg/surfel_graph.hpp"
#include "host/simplify/simplify.hpp"
#include "kernels/backend.hpp"
#include "kernels/mesh.hpp"
#include "kernels/normals.hpp"

namespace dualmap {

struct Scan;

/// Stages 6-7 of one scan: the refined (§4 "3D model refinement"), simplified (§4 "triangle
/// mesh simplifying") planar mesh.
struct PlanesStageResult {
  PlanarMesh planes;
  SimplifyMode mode = SimplifyMode::None;
  size_t triangles_before = 0;  ///< planar triangles of the scan mesh (mode none's count)
  double refine_ms = 0.0, simplify_ms = 0.0;
};

/// Everything the segment pipeline computes for one scan.
struct SegmentScanResult {
  Mesh mesh;
  Normals normals;
  Segmentation seg;
  SurfelGraph graph;
  std::optional<PlanesStageResult> planes;  ///< set when the method simplifies
  double mesh_ms = 0.0, normals_ms = 0.0, method_ms = 0.0, graph_ms = 0.0;  ///< wall times
};

/// Checks, before any work, that `options` suit `method`: Error("--simplify", ...) for a mode
/// other than "none" with a method that does not simplify, or an unknown mode.
void check_segment_options(const SegmentMethod& method, const SegmentOptions& options);

/// Runs build_mesh, estimate_normals, `method` and build_surfel_graph on `scan` with `exec`,
/// then, when method.simplifies, refine_segments and simplify_planes in mode options.simplify.
/// Throws whatever those throw (dualmap::Error naming the scan for bad input), and
/// Error(scan.source, "empty grid ...") for a scan of 0 points (rows or cols 0).
SegmentScanResult segment_scan(const Exec& exec, const Scan& scan, const SegmentMethod& method,
                               const SegmentOptions& options);

/// The files write_segment_scan writes into a folder: labels.pcd, surfels.json, segments.ply,
/// segments.png, plus planes.ply when `with_planes`.
std::vector<std::string> segment_scan_files(bool with_planes);

/// Writes `r`'s outputs into `dir` (created when missing), each file atomically: the four
/// files of write_segment_outputs (docs/segment-outputs.md) and DIR/planes.ply when r.planes
/// is set. Returns the paths written. Throws dualmap::Error naming the file that failed.
std::vector<std::string> write_segment_scan(const std::string& dir, const Scan& scan,
                                            const SegmentScanResult& r);

}  // namespace dualmap
