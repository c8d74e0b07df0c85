// Przybylski & Putz on the simulated 181 x 361 office scan (SICK LMS 200 pattern, 5 mm noise):
// stages 1-5 (segmentation), 6 (refinement) and 7 (simplification, both modes), and the whole
// chain with the mesh and normal kernels in front, per CPU back-end (2 threads); stages 1-7
// also with their outputs reused from iteration to iteration (BM_Stages1to7Reused).
// Run: build/bench/bench_przybylski --benchmark_repetitions=5 --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>

#include "bench/pipeline_allocator.hpp"

#include <chrono>
#include <map>
#include <memory>
#include <string>
#include <stdexcept>

#include "host/seg/przybylski/przybylski.hpp"
#include "host/sim/builtin_scenes.hpp"
#include "host/sim/ray_scene.hpp"
#include "host/sim/scanner.hpp"
#include "host/simplify/refine.hpp"
#include "host/simplify/simplify.hpp"

namespace dualmap {
namespace {

const Scan& office() {
  static const Scan scan = [] {
    const sim::SceneDesc desc = sim::builtin_scene("office", 1);
    const sim::RayScene scene(sim::triangulate_scene(desc));
    sim::ScannerConfig config;
    config.noise_sigma = 0.005;
    Scan s = sim::simulate_scan(scene, config,
                                sim::sensor_pose(desc.sensor.position, desc.sensor.yaw_deg));
    if (s.rows != 181 || s.cols != 361) throw std::runtime_error("office is not 181 x 361");
    return s;
  }();
  return scan;
}

Exec exec_of(const benchmark::State& state) {
  return Exec{static_cast<Backend>(state.range(0)), 2};
}

/// Stages 1-7 after the kernels: segment, refine, simplify (range(1): 1 squares, 2 polygon).
void BM_Stages1to7(benchmark::State& state) {
  const Scan& scan = office();
  const Exec exec = exec_of(state);
  const Mesh mesh = build_mesh(exec, scan);
  const Normals normals = estimate_normals(exec, scan, mesh);
  const SimplifyMode mode = static_cast<SimplifyMode>(state.range(1));
  size_t triangles = 0;
  int segments = 0;
  // Per-stage time (ms per iteration, wall): the stage_ms of stages 1-5, refine, simplify.
  std::map<std::string, double> stage_total;
  using clock = std::chrono::steady_clock;
  auto ms = [](clock::time_point a, clock::time_point b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
  };
  for (auto _ : state) {
    const auto t0 = clock::now();
    const Segmentation seg = segment_przybylski(exec, scan, mesh, normals);
    const auto t1 = clock::now();
    const std::vector<float> xyz = refine_segments(exec, scan, mesh, seg);
    const auto t2 = clock::now();
    const PlanarMesh pm = simplify_planes(mesh, seg, xyz, mode, {}, exec);
    const auto t3 = clock::now();
    triangles = pm.triangle_count();
    segments = seg.segment_count();
    benchmark::DoNotOptimize(pm.tri.data());
    for (const auto& [name, t] : seg.stage_ms) stage_total["ms_" + name] += t;
    stage_total["ms_1-5"] += ms(t0, t1);
    stage_total["ms_6_refine"] += ms(t1, t2);
    stage_total["ms_7_simplify"] += ms(t2, t3);
  }
  if (segments < 10 || triangles == 0) state.SkipWithError("implausible result");
  for (const auto& [name, t] : stage_total)
    state.counters[name] = benchmark::Counter(t, benchmark::Counter::kAvgIterations);
  state.counters["segments"] = segments;
  state.counters["triangles"] = static_cast<double>(triangles);
  state.SetLabel(std::string(backend_name(exec.backend)) + " " + simplify_mode_name(mode));
}

/// Stages 1-7 as a caller that processes scan after scan runs them: one Segmentation, refined
/// positions and PlanarMesh kept across iterations, the library reusing their buffers (the
/// overloads taking the output), so no call gets fresh pages for its results.
void BM_Stages1to7Reused(benchmark::State& state) {
  const Scan& scan = office();
  const Exec exec = exec_of(state);
  const Mesh mesh = build_mesh(exec, scan);
  const Normals normals = estimate_normals(exec, scan, mesh);
  const SimplifyMode mode = static_cast<SimplifyMode>(state.range(1));
  Segmentation seg;
  std::vector<float> xyz;
  PlanarMesh pm;
  std::map<std::string, double> stage_total;
  for (auto _ : state) {
    segment_przybylski(exec, scan, mesh, normals, {}, seg);
    refine_segments(exec, scan, mesh, seg, {}, xyz);
    simplify_planes(mesh, seg, xyz, mode, {}, exec, pm);
    benchmark::DoNotOptimize(pm.tri.data());
    for (const auto& [name, t] : seg.stage_ms) stage_total["ms_" + name] += t;
  }
  if (seg.segment_count() < 10 || pm.triangle_count() == 0)
    state.SkipWithError("implausible result");
  for (const auto& [name, t] : stage_total)
    state.counters[name] = benchmark::Counter(t, benchmark::Counter::kAvgIterations);
  state.counters["segments"] = seg.segment_count();
  state.counters["triangles"] = static_cast<double>(pm.triangle_count());
  state.SetLabel(std::string(backend_name(exec.backend)) + " " + simplify_mode_name(mode) +
                 " reused");
}

/// The same with the mesh and normal kernels in the loop: scan in, planar mesh out.
void BM_ScanToPlanarMesh(benchmark::State& state) {
  const Scan& scan = office();
  const Exec exec = exec_of(state);
  const SimplifyMode mode = static_cast<SimplifyMode>(state.range(1));
  size_t triangles = 0;
  for (auto _ : state) {
    const Mesh mesh = build_mesh(exec, scan);
    const Normals normals = estimate_normals(exec, scan, mesh);
    const Segmentation seg = segment_przybylski(exec, scan, mesh, normals);
    const std::vector<float> xyz = refine_segments(exec, scan, mesh, seg);
    triangles = simplify_planes(mesh, seg, xyz, mode, {}, exec).triangle_count();
  }
  if (triangles == 0) state.SkipWithError("no triangles");
  state.SetLabel(std::string(backend_name(exec.backend)) + " " + simplify_mode_name(mode));
}

/// Each stage alone on TBB, for the breakdown.
void BM_Stage(benchmark::State& state) {
  const Scan& scan = office();
  const Exec exec{Backend::Tbb, 2};
  const Mesh mesh = build_mesh(exec, scan);
  const Normals normals = estimate_normals(exec, scan, mesh);
  const Segmentation seg = segment_przybylski(exec, scan, mesh, normals);
  const std::vector<float> xyz = refine_segments(exec, scan, mesh, seg);
  const int which = static_cast<int>(state.range(0));
  for (auto _ : state) {
    switch (which) {
      case 0: benchmark::DoNotOptimize(build_mesh(exec, scan).nbr.data()); break;
      case 1: benchmark::DoNotOptimize(estimate_normals(exec, scan, mesh).n.data()); break;
      case 2: benchmark::DoNotOptimize(segment_przybylski(exec, scan, mesh, normals).label.data()); break;
      case 3: benchmark::DoNotOptimize(refine_segments(exec, scan, mesh, seg).data()); break;
      case 4: benchmark::DoNotOptimize(simplify_planes(mesh, seg, xyz, SimplifyMode::Squares, {}, exec).tri.data()); break;
      case 5: benchmark::DoNotOptimize(simplify_planes(mesh, seg, xyz, SimplifyMode::Polygon, {}, exec).tri.data()); break;
    }
  }
  static const char* names[] = {"mesh", "normals", "stages 1-5", "stage 6 refine",
                                "stage 7 squares", "stage 7 polygon"};
  state.SetLabel(names[which]);
}

constexpr int kSerial = static_cast<int>(Backend::Serial), kTbb = static_cast<int>(Backend::Tbb),
              kOmp = static_cast<int>(Backend::OpenMP);
BENCHMARK(BM_Stages1to7)
    ->ArgsProduct({{kSerial, kTbb, kOmp}, {1, 2}})
    ->Unit(benchmark::kMillisecond);
// The TBB runs again with the CPU time of every thread of the process (the work the two threads
// share), beside the calling thread's CPU time above.
BENCHMARK(BM_Stages1to7)
    ->ArgsProduct({{kTbb}, {1, 2}})
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Stages1to7Reused)
    ->ArgsProduct({{kSerial, kTbb, kOmp}, {1, 2}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ScanToPlanarMesh)
    ->ArgsProduct({{kSerial, kTbb}, {1, 2}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Stage)->DenseRange(0, 5)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace dualmap

DUALMAP_PIPELINE_BENCHMARK_MAIN()
