// Cupec's segmentation end to end (mesh, normals, Algorithms 1-3) on the simulator's 181 x 361
// office scan and on PCL's 480 x 640 table_scene_mug frame, with points/s per stage as counters.
#include <benchmark/benchmark.h>

#include <chrono>
#include <filesystem>

#include "host/io/scan_io.hpp"
#include "host/seg/cupec/cupec.hpp"
#include "host/sim/builtin_scenes.hpp"
#include "host/sim/ray_scene.hpp"
#include "host/sim/scanner.hpp"
#include "host/sim/scene.hpp"
#include "kernels/mesh.hpp"
#include "kernels/normals.hpp"

namespace dualmap {
namespace {

/// The simulator's office scene as the benchmark scan: SICK LMS 200 on a nodding unit,
/// 181 x 361, 5 mm range noise, scan seed 1 (the scan CupecSim.Office evaluates).
Scan office_scan() {
  const sim::SceneDesc desc = sim::builtin_scene("office", 1);
  sim::ScannerConfig cfg;
  cfg.seed = 1;
  const sim::RayScene rays(sim::triangulate_scene(desc));
  return sim::simulate_scan(rays, cfg, sim::sensor_pose(desc.sensor.position, desc.sensor.yaw_deg));
}

void run_end_to_end(benchmark::State& state, const Scan& scan, Backend backend,
                    const NormalParams& np = {}) {
  const Exec exec{backend, 2};
  double mesh_s = 0, normals_s = 0, grow_s = 0, expand_s = 0, other_s = 0;
  int segments = 0;
  {  // check the result before timing
    const Mesh m = build_mesh(exec, scan);
    const Segmentation seg = segment_cupec(exec, scan, m, estimate_normals(exec, scan, m, np));
    if (seg.segment_count() < 5) state.SkipWithError("too few segments");
  }
  using clock = std::chrono::steady_clock;
  for (auto _ : state) {
    const auto t0 = clock::now();
    const Mesh mesh = build_mesh(exec, scan);
    const auto t1 = clock::now();
    const Normals normals = estimate_normals(exec, scan, mesh, np);
    const auto t2 = clock::now();
    const Segmentation seg = segment_cupec(exec, scan, mesh, normals);
    benchmark::DoNotOptimize(seg.label.data());
    mesh_s += std::chrono::duration<double>(t1 - t0).count();
    normals_s += std::chrono::duration<double>(t2 - t1).count();
    for (const auto& [name, ms] : seg.stage_ms) {
      if (name.find("grow") != std::string::npos) grow_s += ms / 1e3;
      else if (name.find("expand") != std::string::npos) expand_s += ms / 1e3;
      else other_s += ms / 1e3;
    }
    segments = seg.segment_count();
  }
  const double n = static_cast<double>(scan.size()) * static_cast<double>(state.iterations());
  state.counters["segments"] = segments;
  state.counters["mesh_pts/s"] = n / mesh_s;
  state.counters["normals_pts/s"] = n / normals_s;
  state.counters["grow_pts/s"] = n / grow_s;
  state.counters["expand_pts/s"] = n / expand_s;
  state.counters["setup+fit_pts/s"] = n / other_s;
  state.counters["pts/s"] = benchmark::Counter(n, benchmark::Counter::kIsRate);
}

void BM_CupecOffice181x361(benchmark::State& state) {
  static const Scan scan = office_scan();
  run_end_to_end(state, scan, static_cast<Backend>(state.range(0)));
}
BENCHMARK(BM_CupecOffice181x361)
    ->Arg(static_cast<int>(Backend::Tbb))
    ->Arg(static_cast<int>(Backend::OpenMP))
    ->Arg(static_cast<int>(Backend::Serial))
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

/// The same with triangle normals instead of PCA 5 x 5 (docs/cupec.md: accuracy of both).
void BM_CupecOffice181x361TriangleNormals(benchmark::State& state) {
  static const Scan scan = office_scan();
  NormalParams np;
  np.method = NormalMethod::Triangle;
  run_end_to_end(state, scan, static_cast<Backend>(state.range(0)), np);
}
BENCHMARK(BM_CupecOffice181x361TriangleNormals)
    ->Arg(static_cast<int>(Backend::Tbb))
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_CupecTableSceneMug(benchmark::State& state) {
  // The data sits beside the checkout: <source>/../shared/data/real (bench/CMakeLists.txt).
  const std::string path =
      std::string(DUALMAP_SHARED_DATA_DIR) + "/real/table_scene_mug_stereo_textured.pcd";
  if (!std::filesystem::exists(path)) {
    state.SkipWithError("table_scene_mug_stereo_textured.pcd absent");
    return;
  }
  static const Scan scan = read_scan(path);
  run_end_to_end(state, scan, static_cast<Backend>(state.range(0)));
}
BENCHMARK(BM_CupecTableSceneMug)
    ->Arg(static_cast<int>(Backend::Tbb))
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace dualmap

BENCHMARK_MAIN();
