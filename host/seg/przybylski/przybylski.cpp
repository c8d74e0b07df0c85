// Przybylski & Putz §3 plane extraction: the five stages composed, each timed.
#include "host/seg/przybylski/przybylski.hpp"

#include <chrono>
#include <string>

#include "host/core/error.hpp"
#include "host/seg/przybylski/edges.hpp"
#include "host/seg/przybylski/stages.hpp"

namespace dualmap {

Segmentation segment_przybylski(const Exec& exec, const Scan& scan, const Mesh& mesh,
                                const Normals& normals, const PrzybylskiParams& params) {
  Segmentation seg;
  segment_przybylski(exec, scan, mesh, normals, params, seg);
  return seg;
}

void segment_przybylski(const Exec& exec, const Scan& scan, const Mesh& mesh,
                        const Normals& normals, const PrzybylskiParams& params, Segmentation& seg) {
  const size_t n = scan.size();
  if (scan.xyz.size() != 3 * n)
    throw Error("przybylski", "scan has " + std::to_string(scan.xyz.size()) +
                                  " coordinates for " + std::to_string(n) + " points");
  if (mesh.rows != scan.rows || mesh.cols != scan.cols || mesh.nbr.size() != n)
    throw Error("przybylski", "mesh is not the mesh of this " + std::to_string(scan.rows) + "x" +
                                  std::to_string(scan.cols) + " scan");
  if (normals.n.size() != 3 * n)
    throw Error("przybylski", "normals are not the normals of this scan");
  if (!(params.grow_distance > 0.0f) || !(params.d_max > 0.0f) || params.min_points < 0)
    throw Error("przybylski", "grow_distance and d_max must be > 0 and min_points >= 0");

  // The label buffer of `seg` is reused (stage 4 swaps it with its own, kept per thread).
  std::vector<int32_t> label = std::move(seg.label);
  seg.planes.clear();
  seg.stage_ms.clear();
  auto clock = std::chrono::steady_clock::now();
  auto lap = [&](const char* name) {
    const auto now = std::chrono::steady_clock::now();
    seg.stage_ms.emplace_back(name, std::chrono::duration<double, std::milli>(now - clock).count());
    clock = now;
  };
  // The per-edge conditions of stages 1 and 4, data-parallel; the growths then read bits.
  // Kept per thread from call to call (no fresh pages); the tasks read it through `masks`.
  static thread_local przybylski::EdgeMasks masks_buffer;
  przybylski::EdgeMasks& masks = masks_buffer;
  przybylski::edge_masks(exec, scan, mesh, normals, params, masks);
  lap("edge tests");
  int count = 0;
  przybylski::primary_segmentation(exec, scan, mesh, normals, masks, params, label, count);
  lap("primary");
  static thread_local std::vector<przybylski::SegmentFit> fits_buffer;  // no fresh pages
  std::vector<przybylski::SegmentFit>& fits = fits_buffer;
  przybylski::fit_segments(exec, scan, label, count, params, fits);
  lap("fit");
  std::vector<Plane> planes = przybylski::accept_segments(label, fits, params);
  lap("accept");
  przybylski::secondary_segmentation(exec, scan, mesh, masks, label, planes, params);
  lap("secondary");
  przybylski::merge_segments(exec, scan, mesh, label, planes, params);
  lap("merge");
  seg.label = std::move(label);
  seg.planes = std::move(planes);
}

}  // namespace dualmap
