#include "host/pipeline/segment_scan.hpp"

#include <chrono>
#include <filesystem>

#include "host/core/error.hpp"
#include "host/core/scan.hpp"
#include "host/seg/outputs.hpp"
#include "host/simplify/planes_ply.hpp"
#include "host/simplify/refine.hpp"

namespace dualmap {

namespace {
using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}
}  // namespace

void check_segment_options(const SegmentMethod& method, const SegmentOptions& options) {
  parse_simplify_mode(options.simplify);  // throws Error("--simplify", ...) when unknown
  if (options.simplify != "none" && !method.simplifies)
    throw Error("--simplify", "method '" + method.name + "' has no simplification stage");
}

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
  if (method.simplifies) {
    // Stages 6-7 (Przybylski & Putz §4): refined vertices, then the simplified planar mesh
    // (mode none: the refined mesh as it is).
    PlanesStageResult p;
    p.mode = parse_simplify_mode(options.simplify);
    t0 = Clock::now();
    const std::vector<float> refined = refine_segments(exec, scan, r.mesh, r.seg);
    p.refine_ms = ms_since(t0);
    t0 = Clock::now();
    p.planes = simplify_planes(r.mesh, r.seg, refined, p.mode, {}, exec);
    p.simplify_ms = ms_since(t0);
    p.triangles_before = planar_triangle_count(r.mesh, r.seg.label);
    r.planes = std::move(p);
  }
  return r;
}

std::vector<std::string> segment_scan_files(bool with_planes) {
  std::vector<std::string> f = {"labels.pcd", "surfels.json", "segments.ply", "segments.png"};
  if (with_planes) f.push_back("planes.ply");
  return f;
}

std::vector<std::string> write_segment_scan(const std::string& dir, const Scan& scan,
                                            const SegmentScanResult& r) {
  const SegmentOutputPaths p = write_segment_outputs(dir, scan, r.mesh, r.normals, r.seg, r.graph);
  std::vector<std::string> paths = {p.labels_pcd, p.surfels_json, p.segments_ply, p.segments_png};
  if (r.planes) {
    paths.push_back((std::filesystem::path(dir) / "planes.ply").string());
    write_planes_ply(paths.back(), r.planes->planes);
  }
  return paths;
}

}  // namespace dualmap
