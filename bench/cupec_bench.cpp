// Cupec's segmentation end to end (mesh, normals, Algorithms 1-3) on the simulator's 181 x 361
// office scan and on PCL's 480 x 640 table_scene_mug frame, with points/s per stage as counters.
#include <benchmark/benchmark.h>

#include "bench/pipeline_allocator.hpp"

#include <time.h>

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
#include "kernels/normals_element.hpp"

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

/// CPU time of the whole process (all threads), seconds: on a loaded machine the wall time
/// counts the waits for a core, this counts the work.
double process_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

/// Wall seconds of segment_cupec's host stages (its stage_ms), summed over the iterations.
struct StageSeconds {
  double noise = 0, setup = 0, order = 0, grow = 0, expand = 0, fit = 0;
  double growth_work = 0;  ///< Alg. 1's growth time, on whichever thread grew
  void add(const Segmentation& seg) {
    for (const auto& [name, ms] : seg.stage_ms) {
      if (name.find("overlapped") != std::string::npos) {  // not a stage: it overlaps others
        growth_work += ms / 1e3;
        continue;
      }
      double* to = name.find("seed order") != std::string::npos ? &order
                   : name.find("noise") != std::string::npos    ? &noise
                   : name.find("setup") != std::string::npos  ? &setup
                   : name.find("grow") != std::string::npos   ? &grow
                   : name.find("expand") != std::string::npos ? &expand
                                                              : &fit;
      *to += ms / 1e3;
    }
  }
  /// Counters noise_ms .. fit_ms (and order_ms): wall milliseconds per scan.
  void report(benchmark::State& state) const {
    const double it = static_cast<double>(state.iterations());
    state.counters["noise_ms"] = 1e3 * noise / it;
    state.counters["setup_ms"] = 1e3 * setup / it;
    state.counters["order_ms"] = 1e3 * order / it;  // Alg. 1's seed order (seed_order.hpp)
    state.counters["grow_ms"] = 1e3 * grow / it;
    state.counters["expand_ms"] = 1e3 * expand / it;
    state.counters["fit_ms"] = 1e3 * fit / it;
    state.counters["growth_work_ms"] = 1e3 * growth_work / it;
  }
};

void run_end_to_end(benchmark::State& state, const Scan& scan, Backend backend,
                    const NormalParams& np = {}) {
  const Exec exec{backend, 2};
  double mesh_s = 0, normals_s = 0;
  double mesh_cpu = 0, normals_cpu = 0, segment_cpu = 0;
  StageSeconds stages;
  int segments = 0;
  {  // check the result before timing
    const Mesh m = build_mesh(exec, scan);
    const Segmentation seg = segment_cupec(exec, scan, m, estimate_normals(exec, scan, m, np));
    if (seg.segment_count() < 5) state.SkipWithError("too few segments");
  }
  using clock = std::chrono::steady_clock;
  for (auto _ : state) {
    const double c0 = process_cpu_s();
    const auto t0 = clock::now();
    const Mesh mesh = build_mesh(exec, scan);
    const auto t1 = clock::now();
    const double c1 = process_cpu_s();
    const Normals normals = estimate_normals(exec, scan, mesh, np);
    const auto t2 = clock::now();
    const double c2 = process_cpu_s();
    const Segmentation seg = segment_cupec(exec, scan, mesh, normals);
    benchmark::DoNotOptimize(seg.label.data());
    const double c3 = process_cpu_s();
    mesh_cpu += c1 - c0;
    normals_cpu += c2 - c1;
    segment_cpu += c3 - c2;
    mesh_s += std::chrono::duration<double>(t1 - t0).count();
    normals_s += std::chrono::duration<double>(t2 - t1).count();
    stages.add(seg);
    segments = seg.segment_count();
  }
  const double n = static_cast<double>(scan.size()) * static_cast<double>(state.iterations());
  state.counters["segments"] = segments;
  state.counters["mesh_pts/s"] = n / mesh_s;
  state.counters["normals_pts/s"] = n / normals_s;
  state.counters["grow_pts/s"] = n / stages.grow;
  state.counters["expand_pts/s"] = n / stages.expand;
  state.counters["setup+fit_pts/s"] = n / (stages.noise + stages.setup + stages.fit);
  state.counters["pts/s"] = benchmark::Counter(n, benchmark::Counter::kIsRate);
  // Work per scan in CPU milliseconds of all threads (stage by stage): on a quiet 2-core
  // machine the wall time of a parallel stage is about half of it.
  const double it = static_cast<double>(state.iterations());
  state.counters["mesh_cpu_ms"] = 1e3 * mesh_cpu / it;
  state.counters["normals_cpu_ms"] = 1e3 * normals_cpu / it;
  state.counters["cupec_cpu_ms"] = 1e3 * segment_cpu / it;
  stages.report(state);  // wall milliseconds per scan of the host stages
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

/// Algorithms 1-3 alone (segment_cupec on the office scan's mesh and normals, computed once):
/// the serial host stage the speed work on host/seg/cupec targets. Arg: back-end of the
/// per-vertex setup (noise, adjacency); the rest is serial either way. cpu_time is the main
/// thread's, so with Serial it is all the work, unaffected by waits for a core.
void BM_CupecHostOffice181x361(benchmark::State& state) {
  static const Scan scan = office_scan();
  const Exec exec{static_cast<Backend>(state.range(0)), 2};
  static const Mesh mesh = build_mesh(exec, scan);
  static const Normals normals = estimate_normals(exec, scan, mesh);
  StageSeconds stages;
  for (auto _ : state) {
    const Segmentation seg = segment_cupec(exec, scan, mesh, normals);
    benchmark::DoNotOptimize(seg.label.data());
    stages.add(seg);
  }
  stages.report(state);
}
BENCHMARK(BM_CupecHostOffice181x361)
    ->Arg(static_cast<int>(Backend::Serial))
    ->Arg(static_cast<int>(Backend::Tbb))
    ->Unit(benchmark::kMillisecond);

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

/// The PCA 5 x 5 normals of the office scan alone: arg 0 = the per-element reference loop
/// (gpu::normal_at for every vertex, serial: what estimate_normals ran before its row loop),
/// 1 = estimate_normals serial, 2 = estimate_normals TBB x 2 (the same bits, NormalsPcaRows).
void BM_PcaNormalsOffice181x361(benchmark::State& state) {
  static const Scan scan = office_scan();
  static const Mesh mesh = build_mesh(Exec{Backend::Serial, 1}, scan);
  const NormalParams np;
  const gpu::NormalParamsGpu prm = normal_params_gpu(scan, np);
  Normals ref;
  ref.n.resize(3 * scan.size());
  ref.planarity.resize(scan.size());
  for (auto _ : state) {
    if (state.range(0) == 0) {
      for (int r = 0; r < scan.rows; ++r)
        for (int c = 0; c < scan.cols; ++c) {
          const size_t i = static_cast<size_t>(r) * scan.cols + c;
          gpu::vec3 n;
          gpu::normal_at(scan.xyz.data(), mesh.tri.data(), mesh.nbr.data(), r, c, prm, n,
                         ref.planarity[i]);
          gpu::store_point(ref.n.data(), static_cast<gpu::uint>(i), n);
        }
      benchmark::DoNotOptimize(ref.n.data());
    } else {
      const Exec exec{state.range(0) == 1 ? Backend::Serial : Backend::Tbb, 2};
      const Normals n = estimate_normals(exec, scan, mesh, np);
      benchmark::DoNotOptimize(n.n.data());
    }
  }
  state.counters["pts/s"] = benchmark::Counter(
      static_cast<double>(scan.size()) * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PcaNormalsOffice181x361)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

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

DUALMAP_PIPELINE_BENCHMARK_MAIN()
