#pragma once
// The per-scan part of `dualmap map`, shared with `dualmap batch --map`: the segmentation the
// dual map is built from (a registered method, or the scan's own labels: "truth").
#include <string>
#include <vector>

#include "host/seg/methods.hpp"
#include "host/seg/segmentation.hpp"
#include "kernels/backend.hpp"

namespace dualmap {

struct Scan;

/// The pseudo-method "truth": segmentation_from_labels(scan), the simulator's ground truth
/// (throws Error(scan.source, ...) for a scan without labels).
const SegmentMethod& truth_method();

/// "truth" -> truth_method(), else find_segment_method(name) (Error("--method", ...) when
/// unknown), so a command can fail before reading anything.
const SegmentMethod& find_map_method(const std::string& name);

/// Throws Error("--method", ...) unless `method` is "truth" or a registered method.
void check_map_method(const std::string& method);

/// The segmentation of `scan` for the dual map: truth_method() straight from the labels;
/// otherwise build_mesh, estimate_normals and the method with `options`. Throws
/// dualmap::Error for bad input.
Segmentation segment_for_map(const Exec& exec, const Scan& scan, const SegmentMethod& method,
                             const SegmentOptions& options);

/// segment_for_map with find_map_method(method).
Segmentation segment_for_map(const Exec& exec, const Scan& scan, const std::string& method,
                             const SegmentOptions& options);

/// The files write_dual_map writes: map.bt, planes.ply, voxels.ply, map.json, map.png.
const std::vector<std::string>& dual_map_files();

}  // namespace dualmap
