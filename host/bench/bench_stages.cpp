#include "host/bench/bench_stages.hpp"

#include <cmath>
#include <cstdio>

#include "host/core/error.hpp"
#include "host/dualmap/dual_map.hpp"
#include "host/dualmap/truth_segmentation.hpp"
#include "host/pipeline/segment_scan.hpp"
#include "host/seg/methods.hpp"
#include "host/sim/ray_scene.hpp"
#include "host/sim/scanner.hpp"
#include "host/sim/scene_json.hpp"
#include "kernels/normals_compare.hpp"
#include "kernels/octree_keys.hpp"
#include "kernels/planarity.hpp"
#include "kernels/points.hpp"

namespace dualmap::bench {

std::string ScanSize::name() const { return std::to_string(rows) + "x" + std::to_string(cols); }

ScanSize parse_size(const std::string& text) {
  int r = 0, c = 0;
  char extra = 0;
  if (std::sscanf(text.c_str(), "%dx%d%c", &r, &c, &extra) != 2 || r < 2 || c < 2 || r > 8192 ||
      c > 8192)
    throw Error("--sizes", "expected ROWSxCOLS with 2..8192 each, got '" + text + "'");
  return {r, c};
}

std::vector<ScanSize> parse_sizes(const std::string& text) {
  std::vector<ScanSize> sizes;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos
                                                                           : comma - start);
    sizes.push_back(parse_size(item));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return sizes;
}

std::vector<ScanSize> default_sizes() { return {{181, 361}, {226, 360}, {480, 640}, {1024, 2048}}; }

BenchInput make_bench_input(const ScanSize& size) {
  BenchInput in;
  in.size = size;
  const sim::SceneDesc desc = sim::load_scene("office", 1);
  const sim::RayScene rays(sim::triangulate_scene(desc));
  sim::ScannerConfig cfg;
  cfg.step_deg = cfg.fan_deg / (size.cols - 1);
  cfg.tilt_step_deg = (cfg.tilt_max_deg - cfg.tilt_min_deg) / (size.rows - 1);
  cfg.want_range = true;
  const Exec serial{Backend::Serial, 1};
  in.scan = sim::simulate_scan(rays, cfg, sim::sensor_pose(desc.sensor.position, desc.sensor.yaw_deg),
                               Exec{Backend::Tbb, 0});
  in.scan.source = "simulated:office " + size.name();
  if (in.scan.rows != size.rows || in.scan.cols != size.cols)
    throw Error("bench", "simulated " + std::to_string(in.scan.rows) + "x" +
                             std::to_string(in.scan.cols) + " instead of " + size.name());
  in.mesh = build_mesh(serial, in.scan);
  in.normals = estimate_normals(serial, in.scan, in.mesh);
  in.truth = segmentation_from_labels(in.scan);
  return in;
}

float float_tolerance(Backend b) { return b == Backend::Vulkan ? kGpuNormalTol : 0.0f; }

std::string compare_outputs(const StageOutput& ref, const StageOutput& got, float tol) {
  if (ref.floats.size() != got.floats.size() || ref.ints.size() != got.ints.size())
    return "different number of outputs";
  for (size_t k = 0; k < ref.floats.size(); ++k) {
    const auto &a = ref.floats[k], &b = got.floats[k];
    if (a.size() != b.size())
      return "floats[" + std::to_string(k) + "] size " + std::to_string(b.size()) +
             " != " + std::to_string(a.size());
    for (size_t i = 0; i < a.size(); ++i) {
      const bool same = std::isnan(a[i]) ? std::isnan(b[i]) : !std::isnan(b[i]) &&
                                                                  std::fabs(a[i] - b[i]) <= tol;
      if (!same) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "floats[%zu][%zu]: %.9g != serial %.9g (tolerance %g)", k,
                      i, b[i], a[i], tol);
        return buf;
      }
    }
  }
  for (size_t k = 0; k < ref.ints.size(); ++k) {
    const auto &a = ref.ints[k], &b = got.ints[k];
    if (a.size() != b.size())
      return "ints[" + std::to_string(k) + "] size " + std::to_string(b.size()) +
             " != " + std::to_string(a.size());
    for (size_t i = 0; i < a.size(); ++i)
      if (a[i] != b[i])
        return "ints[" + std::to_string(k) + "][" + std::to_string(i) + "]: " +
               std::to_string(b[i]) + " != serial " + std::to_string(a[i]);
  }
  return "";
}

namespace {

template <class T>
std::vector<int64_t> as_ints(const std::vector<T>& v) {
  return std::vector<int64_t>(v.begin(), v.end());
}

StageOutput run_points(const Exec& e, const BenchInput& in) {
  return {{points_from_ranges(e, in.scan)}, {}};
}

StageOutput run_mesh(const Exec& e, const BenchInput& in) {
  const Mesh m = build_mesh(e, in.scan);
  return {{}, {as_ints(m.tri), as_ints(m.nbr)}};
}

StageOutput run_normals(const Exec& e, const BenchInput& in, NormalMethod method) {
  NormalParams p;
  p.method = method;
  Normals n = estimate_normals(e, in.scan, in.mesh, p);
  return {{std::move(n.n), std::move(n.planarity)}, {}};
}

/// The normals stages' check: compare_normals (grazing normals up to sign), with the measured
/// max |diff| and the number of sign-free vertices as the note.
std::string check_normals(const BenchInput& in, const StageOutput& ref, const StageOutput& got,
                          float tol, std::string& note) {
  if (ref.floats.size() != 2 || got.floats.size() != 2) return "different number of outputs";
  Normals a, b;
  a.n = ref.floats[0];
  a.planarity = ref.floats[1];
  b.n = got.floats[0];
  b.planarity = got.floats[1];
  const NormalsAgreement ag = compare_normals(in.scan, a, b, tol);
  char buf[120];
  std::snprintf(buf, sizeof buf, "max |diff| %.3g", ag.max_diff);
  note = buf;
  if (ag.sign_free > 0)
    note += ", " + std::to_string(ag.sign_free) + " grazing normal(s) up to sign";
  return ag.mismatch;
}

StageOutput run_planarity(const Exec& e, const BenchInput& in) {
  return {{}, {as_ints(label_by_adjacent_planes(e, in.scan, in.mesh, in.normals, in.truth.label,
                                                in.truth.planes))}};
}

StageOutput run_octree_keys(const Exec& e, const BenchInput& in) {
  const PointKeys k = point_keys(e, OctreeGrid{}, in.scan.xyz.data(), in.scan.size());
  std::vector<int64_t> codes(k.code.begin(), k.code.end());
  return {{}, {std::move(codes), {static_cast<int64_t>(k.outside), static_cast<int64_t>(k.invalid)}}};
}

StageOutput run_segment(const Exec& e, const BenchInput& in, const char* method) {
  SegmentOptions o;
  const SegmentScanResult r = segment_scan(e, in.scan, find_segment_method(method), o);
  StageOutput out;
  out.ints.push_back(as_ints(r.seg.label));
  out.ints.push_back({r.seg.segment_count(), static_cast<int64_t>(r.graph.edges.size())});
  if (r.planes) out.ints.push_back({static_cast<int64_t>(r.planes->planes.triangle_count())});
  return out;
}

StageOutput run_map_insertion(const Exec& e, const BenchInput& in) {
  DualMap map;
  const ScanInsertReport r = map.add_scan(e, in.scan, in.truth);
  return {{map.nonplanar_points()},
          {{static_cast<int64_t>(map.octree().leaf_count()),
            static_cast<int64_t>(map.octree().occupied_count()),
            static_cast<int64_t>(map.planes().size()), static_cast<int64_t>(r.planar_points),
            static_cast<int64_t>(r.nonplanar_points)}}};
}

}  // namespace

const std::vector<StageDef>& bench_stages() {
  static const std::vector<StageDef> stages = {
      {"points", true, true, &run_points, {}},
      {"mesh", true, true, &run_mesh, {}},
      {"normals triangle", true, true,
       [](const Exec& e, const BenchInput& in) { return run_normals(e, in, NormalMethod::Triangle); },
       &check_normals},
      {"normals pca", true, true,
       [](const Exec& e, const BenchInput& in) { return run_normals(e, in, NormalMethod::Pca); },
       &check_normals},
      {"planarity", true, true, &run_planarity, {}},
      {"octree keys", true, true, &run_octree_keys, {}},
      {"segment cupec", false, true,
       [](const Exec& e, const BenchInput& in) { return run_segment(e, in, "cupec"); }, {}},
      {"segment przybylski", false, true,
       [](const Exec& e, const BenchInput& in) { return run_segment(e, in, "przybylski"); }, {}},
      {"map insertion", false, true, &run_map_insertion, {}},
  };
  return stages;
}

}  // namespace dualmap::bench
