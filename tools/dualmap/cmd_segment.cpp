// dualmap segment: segment a scan into planar segments with a registered method (Cupec
// ARP3D.TR3 or Przybylski & Putz) and write the shared outputs (docs/segment-outputs.md).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "host/core/error.hpp"
#include "host/io/scan_io.hpp"
#include "host/pipeline/segment_scan.hpp"
#include "host/seg/methods.hpp"
#include "host/seg/outputs.hpp"
#include "host/seg/surfel_graph.hpp"
#include "host/simplify/planes_ply.hpp"
#include "host/simplify/refine.hpp"
#include "host/simplify/simplify.hpp"
#include "host/sim/builtin_scenes.hpp"
#include "host/sim/ray_scene.hpp"
#include "host/sim/scanner.hpp"
#include "host/sim/scene_json.hpp"
#include "kernels/mesh.hpp"
#include "kernels/normals.hpp"
#include "tools/dualmap/commands.hpp"

namespace dualmap::cli {

namespace {

struct SegmentArgs {
  std::string input, scene, method, out, simplify = "none";
  uint64_t scene_seed = 1;
  SegmentOptions options;
  Exec exec;
};

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

Scan load_input(const SegmentArgs& a, double& ms, std::string& stage) {
  const auto t0 = Clock::now();
  Scan scan;
  if (!a.scene.empty()) {
    const sim::SceneDesc desc = sim::load_scene(a.scene, a.scene_seed);
    const Pose pose = sim::sensor_pose(desc.sensor.position, desc.sensor.yaw_deg);
    sim::ScannerConfig config;
    config.seed = a.scene_seed;
    const sim::RayScene rays(sim::triangulate_scene(desc));
    scan = sim::simulate_scan(rays, config, pose, a.exec);
    scan.source = "simulated:" + desc.name;
    stage = "simulate";
  } else {
    scan = read_scan(a.input);
    stage = "read";
  }
  ms = ms_since(t0);
  return scan;
}

void run_segment(const SegmentArgs& a) {
  if (a.input.empty() == a.scene.empty())
    throw Error("segment", "give either an input scan file or --scene NAME (one of them)");
  const SegmentMethod& method = find_segment_method(a.method);  // fails before any work
  if (a.simplify != "none" && !method.simplifies)
    throw Error("--simplify", "method '" + method.name + "' has no simplification stage");
  SegmentOptions options = a.options;
  options.simplify = a.simplify;

  std::string load_stage;
  double load_ms = 0.0;
  const Scan scan = load_input(a, load_ms, load_stage);

  const SegmentScanResult res = segment_scan(a.exec, scan, method, options);
  const Mesh& mesh = res.mesh;
  const Normals& normals = res.normals;
  const Segmentation& seg = res.seg;
  const SurfelGraph& graph = res.graph;
  const double mesh_ms = res.mesh_ms, normals_ms = res.normals_ms, method_ms = res.method_ms,
               graph_ms = res.graph_ms;
  auto t0 = Clock::now();
  const SegmentOutputPaths paths = write_segment_outputs(a.out, scan, mesh, normals, seg, graph);
  const double write_ms = ms_since(t0);
  // Stages 6-7 (Przybylski & Putz §4) for methods that simplify: refined, simplified planar
  // mesh -> DIR/planes.ply (mode none: the refined mesh as it is).
  double refine_ms = 0.0, simplify_ms = 0.0;
  size_t planar_before = 0, planar_after = 0;
  std::string planes_path;
  if (method.simplifies) {
    t0 = Clock::now();
    const std::vector<float> refined = refine_segments(a.exec, scan, mesh, seg);
    refine_ms = ms_since(t0);
    t0 = Clock::now();
    const PlanarMesh planes =
        simplify_planes(mesh, seg, refined, parse_simplify_mode(a.simplify));
    simplify_ms = ms_since(t0);
    planar_before = planar_triangle_count(mesh, seg.label);
    planar_after = planes.triangle_count();
    planes_path = a.out + "/planes.ply";
    write_planes_ply(planes_path, planes);
  }

  std::printf("%s: %dx%d scan, %zu valid points, method %s, back-end %s x%d\n",
              scan.source.c_str(), scan.rows, scan.cols, scan.valid_count(), method.name.c_str(),
              backend_name(a.exec.backend), thread_count(a.exec));
  std::printf("segments: %d   adjacent pairs: %zu\n", seg.segment_count(), graph.edges.size());
  std::printf("stage times (ms):\n  %-22s %9.2f\n  %-22s %9.2f\n  %-22s %9.2f\n", load_stage.c_str(),
              load_ms, "mesh", mesh_ms, "normals", normals_ms);
  for (const auto& [name, ms] : seg.stage_ms) std::printf("  %-22s %9.2f\n", name.c_str(), ms);
  std::printf("  %-22s %9.2f\n  %-22s %9.2f\n  %-22s %9.2f\n", ("method " + method.name).c_str(),
              method_ms, "surfel graph", graph_ms, "write outputs", write_ms);
  if (method.simplifies)
    std::printf("  %-22s %9.2f\n  %-22s %9.2f\nplanar triangles: %zu -> %zu (--simplify %s)\n",
                "refine", refine_ms, ("simplify " + a.simplify).c_str(), simplify_ms,
                planar_before, planar_after, a.simplify.c_str());
  std::printf("wrote %s, %s, %s, %s\n", paths.labels_pcd.c_str(), paths.surfels_json.c_str(),
              paths.segments_ply.c_str(), paths.segments_png.c_str());
  if (!planes_path.empty()) std::printf("wrote %s\n", planes_path.c_str());
}

std::string method_list() {
  std::string s;
  for (const SegmentMethod& m : segment_methods()) s += "\n    " + m.name + ": " + m.description;
  return s.empty() ? "\n    (none registered in this build)" : s;
}

}  // namespace

void add_segment_command(CLI::App& app) {
  CLI::App* sub = app.add_subcommand(
      "segment",
      "Segment a scan into planar segments (Cupec ARP3D.TR3 or Przybylski & Putz) and write\n"
      "DIR/labels.pcd, DIR/surfels.json, DIR/segments.ply and DIR/segments.png");
  auto a = std::make_shared<SegmentArgs>();
  sub->add_option("input", a->input, "Scan file: .pcd or 3DTK .3d (with its .pose)");
  sub->add_option("--scene", a->scene, "Simulate this built-in scene (or JSON scene file) instead");
  sub->add_option("--scene-seed", a->scene_seed, "Seed of the simulated scan (with --scene)")
      ->capture_default_str();
  sub->add_option("--method", a->method, "Segmentation method:" + method_list())->required();
  sub->add_option_function<double>(
      "--sigma-p",
      [a](double v) {
        if (!(v > 0.0 && std::isfinite(v))) throw Error("--sigma-p", "must be a number > 0 (metres)");
        a->options.sigma_p = v;
      },
      "Point-plane distance threshold, metres (default: the method's)");
  sub->add_option_function<double>(
      "--sigma-n",
      [a](double v) {
        if (!(v > 0.0 && v < 2.0)) throw Error("--sigma-n", "must lie in (0, 2) (|n_i - n| of unit normals)");
        a->options.sigma_n = v;
      },
      "Normal-difference threshold |n_i - n| (default: the method's)");
  sub->add_option_function<int>(
      "--min-size",
      [a](int v) {
        if (v < 1) throw Error("--min-size", "must be >= 1 point");
        a->options.min_size = v;
      },
      "Smallest segment kept, points (default: the method's)");
  sub->add_option("--seed", a->options.seed, "Seed of the method's random choices")
      ->capture_default_str();
  sub->add_option("--simplify", a->simplify,
                  "Planar mesh simplification for methods that have it: squares, polygon or none")
      ->capture_default_str()
      ->check(CLI::IsMember({"squares", "polygon", "none"}));
  sub->add_option("--out", a->out, "Output folder (created if missing)")->required();
  add_exec_options(sub, a->exec);
  sub->callback([a] { run_segment(*a); });
}

}  // namespace dualmap::cli
