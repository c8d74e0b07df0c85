// dualmap map: Build a dual map (planar meshes + octree occupancy map) from one or more scans.
#include <Eigen/Geometry>
#include <iostream>

#include "host/core/error.hpp"
#include "host/dualmap/dual_map_io.hpp"
#include "host/io/pose_list.hpp"
#include "host/io/scan_io.hpp"
#include "host/pipeline/map_scan.hpp"
#include "host/seg/methods.hpp"
#include "host/sim/ray_scene.hpp"
#include "host/sim/scanner.hpp"
#include "host/sim/scene_json.hpp"
#include "tools/dualmap/commands.hpp"
#include "tools/dualmap/pipeline_options.hpp"

namespace dualmap::cli {

namespace {

struct MapOptions {
  std::vector<std::string> inputs;
  std::string scene;
  std::string method = "przybylski";
  DualMapOptions map;  // --resolution, --depth, --free-space, --max-range
  std::string poses;
  bool from_3dtk_frame = false;  // --3dtk-frame: PCDs in 3DTK's frame and centimetres
  std::string out;
  uint64_t seed = 1;
  Exec exec;
};

Segmentation segment(const MapOptions& o, const Scan& scan) {
  SegmentOptions so;
  so.seed = o.seed;
  return segment_for_map(o.exec, scan, o.method, so);
}

void run(const MapOptions& o) {
  if (o.inputs.empty() == o.scene.empty())
    throw Error("map", "give either input scans or --scene NAME (not both)");
  check_map_method(o.method);  // fail before reading anything
  std::vector<Scan> scans;
  if (!o.scene.empty()) {
    const sim::SceneDesc desc = sim::load_scene(o.scene, o.seed, 0);
    const sim::RayScene rs(sim::triangulate_scene(desc));
    sim::ScannerConfig cfg;
    cfg.seed = o.seed;
    scans.push_back(sim::simulate_scan(rs, cfg, sim::sensor_pose(desc.sensor.position, desc.sensor.yaw_deg), o.exec));
    scans.back().source = "simulated:" + desc.name;
  }
  for (const std::string& path : o.inputs)
    scans.push_back(read_scan(path, ScanReadOptions{.label_field = {}, .from_3dtk_frame = o.from_3dtk_frame}));
  if (!o.poses.empty()) {
    const std::vector<Pose> poses = read_pose_list(o.poses);
    if (poses.size() != scans.size())
      throw Error(o.poses, "has " + std::to_string(poses.size()) + " poses for " +
                               std::to_string(scans.size()) + " scans");
    for (size_t i = 0; i < scans.size(); ++i) scans[i].viewpoint = poses[i];
  }
  DualMap map(o.map);
  for (const Scan& scan : scans) {
    const Segmentation seg = segment(o, scan);
    const ScanInsertReport r = map.add_scan(o.exec, scan, seg);
    std::cout << scan.source << ": " << seg.segment_count() << " segments (" << r.planes_new
              << " new planes, " << r.planes_merged << " merged), " << r.planar_points
              << " planar and " << r.nonplanar_points << " non-planar points";
    if (r.outside) std::cout << ", " << r.outside << " outside the octree cube (not inserted)";
    std::cout << "\n";
  }
  map.finish();
  write_dual_map(o.out, map);
  std::cout << "map: " << map.planes().size() << " planes, " << map.octree().leaf_count()
            << " octree leaves (" << map.octree().occupied_count() << " occupied) -> " << o.out
            << "/{map.bt,planes.ply,voxels.ply,map.json,map.png}\n";
}

}  // namespace

void add_map_command(CLI::App& app) {
  CLI::App* sub = app.add_subcommand("map", "Build a dual map (planar meshes + octree occupancy map) from one or more scans");
  auto o = std::make_shared<MapOptions>();
  sub->add_option("inputs", o->inputs, "Scans (PCD, 3DTK .3d with its .pose, ...)");
  sub->add_flag("--3dtk-frame", o->from_3dtk_frame,
                "The PCDs are in 3DTK's frame and centimetres: convert them to metres, z up");
  sub->add_option("--scene", o->scene, "Simulate one scan of a built-in scene or scene JSON instead");
  sub->add_option("--method", o->method,
                  "Segmentation method (a registered one, or 'truth': the scan's own labels)")
      ->default_val("przybylski");
  add_map_grid_options(sub, o->map);
  sub->add_option("--poses", o->poses, "Pose list: one line 'x y z qx qy qz qw' per scan");
  sub->add_option("--seed", o->seed, "Seed of the simulated scan and of random choices")->default_val(1);
  sub->add_option("--out", o->out, "Output folder")->required();
  add_exec_options(sub, o->exec);
  sub->callback([o] { run(*o); });
}

}  // namespace dualmap::cli
