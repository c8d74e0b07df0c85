// dualmap segment: segment a scan into planar segments with a registered method (Cupec
// ARP3D.TR3 or Przybylski & Putz) and write the shared outputs (docs/segment-outputs.md).
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

#include "host/core/error.hpp"
#include "host/io/scan_io.hpp"
#include "host/pipeline/segment_scan.hpp"
#include "host/seg/methods.hpp"
#include "host/sim/builtin_scenes.hpp"
#include "host/sim/ray_scene.hpp"
#include "host/sim/scanner.hpp"
#include "host/sim/scene_json.hpp"
#include "tools/dualmap/commands.hpp"
#include "tools/dualmap/pipeline_options.hpp"

namespace dualmap::cli {

namespace {

struct SegmentArgs {
  std::string input, scene, method, out;
  uint64_t scene_seed = 1;
  bool from_3dtk_frame = false;  // --3dtk-frame: a PCD in 3DTK's frame and centimetres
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
    scan = read_scan(a.input, ScanReadOptions{.label_field = {}, .from_3dtk_frame = a.from_3dtk_frame});
    stage = "read";
  }
  ms = ms_since(t0);
  return scan;
}

void run_segment(const SegmentArgs& a) {
  if (a.input.empty() == a.scene.empty())
    throw Error("segment", "give either an input scan file or --scene NAME (one of them)");
  const SegmentMethod& method = find_segment_method(a.method);  // fails before any work
  check_segment_options(method, a.options);

  std::string load_stage;
  double load_ms = 0.0;
  const Scan scan = load_input(a, load_ms, load_stage);

  const SegmentScanResult res = segment_scan(a.exec, scan, method, a.options);
  const Segmentation& seg = res.seg;
  const auto t0 = Clock::now();
  const std::vector<std::string> paths = write_segment_scan(a.out, scan, res);
  const double write_ms = ms_since(t0);

  std::printf("%s: %dx%d scan, %zu valid points, method %s, back-end %s x%d\n",
              scan.source.c_str(), scan.rows, scan.cols, scan.valid_count(), method.name.c_str(),
              backend_name(a.exec.backend), thread_count(a.exec));
  std::printf("segments: %d   adjacent pairs: %zu\n", seg.segment_count(), res.graph.edges.size());
  std::printf("stage times (ms):\n  %-22s %9.2f\n  %-22s %9.2f\n  %-22s %9.2f\n", load_stage.c_str(),
              load_ms, "mesh", res.mesh_ms, "normals", res.normals_ms);
  for (const auto& [name, ms] : seg.stage_ms) std::printf("  %-22s %9.2f\n", name.c_str(), ms);
  std::printf("  %-22s %9.2f\n  %-22s %9.2f\n", ("method " + method.name).c_str(), res.method_ms,
              "surfel graph", res.graph_ms);
  if (res.planes)
    std::printf("  %-22s %9.2f\n  %-22s %9.2f\n", "refine", res.planes->refine_ms,
                ("simplify " + a.options.simplify).c_str(), res.planes->simplify_ms);
  std::printf("  %-22s %9.2f\n", "write outputs", write_ms);
  if (res.planes)
    std::printf("planar triangles: %zu -> %zu (--simplify %s), seam triangles: %zu\n",
                res.planes->triangles_before, res.planes->planes.triangle_count(),
                a.options.simplify.c_str(), res.planes->planes.seam_count());
  std::printf("wrote");
  for (size_t i = 0; i < paths.size(); ++i)
    std::printf("%s %s", i ? "," : "", paths[i].c_str());
  std::printf("\n");
}

}  // namespace

void add_segment_command(CLI::App& app) {
  CLI::App* sub = app.add_subcommand(
      "segment",
      "Segment a scan into planar segments (Cupec ARP3D.TR3 or Przybylski & Putz) and write\n"
      "DIR/labels.pcd, DIR/surfels.json, DIR/segments.ply and DIR/segments.png");
  auto a = std::make_shared<SegmentArgs>();
  sub->add_option("input", a->input, "Scan file: .pcd or 3DTK .3d (with its .pose)");
  sub->add_flag("--3dtk-frame", a->from_3dtk_frame,
                "The PCD is in 3DTK's frame and centimetres (x right, y up, z forward): convert "
                "it to metres, z up (README 'Frames and units')");
  sub->add_option("--scene", a->scene, "Simulate this built-in scene (or JSON scene file) instead");
  sub->add_option("--scene-seed", a->scene_seed, "Seed of the simulated scan (with --scene)")
      ->capture_default_str();
  sub->add_option("--method", a->method, "Segmentation method:" + method_list())->required();
  add_segment_method_options(sub, a->options);
  sub->add_option("--out", a->out, "Output folder (created if missing)")->required();
  add_exec_options(sub, a->exec);
  sub->callback([a] { run_segment(*a); });
}

}  // namespace dualmap::cli
