#include "host/pipeline/segment_scan.hpp"

#include <chrono>

#include "host/core/error.hpp"
#include "host/core/scan.hpp"

namespace dualmap {

namespace {
using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}
}  // namespace

SegmentScanResult segment_scan(const Exec& exec, const Scan& scan, const SegmentMethod& method,
                               const SegmentOptions& options) {
  // A 0 x N grid has nothing to segment and no picture to draw: say so before any output.
  if (scan.size() == 0)
    throw Error(scan.source, "empty grid (" + std::to_string(scan.rows) + " x " +
                                 std::to_string(scan.cols) + " points): nothing to segment");
  SegmentScanResult r;
  auto t0 = Clock::now();
  r.mesh = build_mesh(exec, scan);
  r.mesh_ms = ms_since(t0);
  t0 = Clock::now();
  r.normals = estimate_normals(exec, scan, r.mesh);
  r.normals_ms = ms_since(t0);
  t0 = Clock::now();
  r.seg = method.run(exec, scan, r.mesh, r.normals, options);
  r.method_ms = ms_since(t0);
  t0 = Clock::now();
  r.graph = build_surfel_graph(scan, r.mesh, r.seg);
  r.graph_ms = ms_since(t0);
  return r;
}

}  // namespace dualmap
