// Vulkan back-end benchmarks (issue 3, "Benchmarks"): every ported kernel at the four scan
// sizes on TBB and on Vulkan, Vulkan measured end to end (upload + dispatch + download: the
// benchmark's time) and kernel-only (timestamp queries: counter kernel_ms), plus the
// empty-dispatch baseline. Each benchmark first checks its result against Serial. At the end a
// table gives the medians and the ratios to TBB. Run:
//   VK_DRIVER_FILES=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json build/bench/bench_vulkan
//     --benchmark_repetitions=5 --benchmark_report_aggregates_only=true   (one line)
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "host/core/error.hpp"
#include "host/core/scan.hpp"
#include "host/vk/available.hpp"
#include "kernels/mesh.hpp"
#include "kernels/normals.hpp"
#include "kernels/octree_keys.hpp"
#include "kernels/vulkan/dispatch.hpp"

namespace dualmap {
namespace {

const int kSizes[][2] = {{181, 361}, {226, 360}, {480, 640}, {1024, 2048}};

/// A rows x cols spherical grid (elevation +-30 deg, azimuth +-90 deg, x forward) from the
/// centre of a 10 x 8 x 3 m room with a 1 m box 2.5 m ahead; rays above 25 deg elevation see
/// no return (a skylight), range noise 5 mm.
Scan room_scan(int rows, int cols) {
  Scan s;
  s.resize(rows, cols);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.005);
  const double pi = 3.14159265358979323846;
  for (int r = 0; r < rows; ++r) {
    const double el = (r - (rows - 1) / 2.0) / (rows - 1) * (pi / 3);
    for (int c = 0; c < cols; ++c) {
      const double az = (c - (cols - 1) / 2.0) / (cols - 1) * pi;
      const double d[3] = {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
      if (el > 25 * pi / 180) continue;
      const double room[3] = {5.0, 4.0, 1.5};
      double t = 1e30;
      for (int k = 0; k < 3; ++k)
        if (std::fabs(d[k]) > 1e-12) t = std::min(t, room[k] / std::fabs(d[k]));
      // Box [2, 3] x [-0.5, 0.5] x [-1.5, -0.5]: slab test.
      const double lo[3] = {2.0, -0.5, -1.5}, hi[3] = {3.0, 0.5, -0.5};
      double t0 = 0, t1 = 1e30;
      for (int k = 0; k < 3; ++k) {
        if (std::fabs(d[k]) < 1e-12) {
          if (0 < lo[k] || 0 > hi[k]) t1 = -1;
          continue;
        }
        double a = lo[k] / d[k], b = hi[k] / d[k];
        if (a > b) std::swap(a, b);
        t0 = std::max(t0, a);
        t1 = std::min(t1, b);
      }
      if (t1 >= t0 && t0 > 0) t = std::min(t, t0);
      t += noise(rng);
      const size_t i = static_cast<size_t>(r) * cols + c;
      for (int k = 0; k < 3; ++k) s.xyz[3 * i + k] = static_cast<float>(t * d[k]);
    }
  }
  return s;
}

const Scan& scan_of_size(int rows, int cols) {
  static std::map<std::pair<int, int>, Scan> cache;
  auto it = cache.find({rows, cols});
  if (it == cache.end()) it = cache.emplace(std::make_pair(rows, cols), room_scan(rows, cols)).first;
  return it->second;
}

const Mesh& mesh_of(const Scan& s) {
  static std::map<const Scan*, Mesh> cache;
  auto it = cache.find(&s);
  if (it == cache.end()) it = cache.emplace(&s, build_mesh(Exec{Backend::Tbb, 0}, s)).first;
  return it->second;
}

/// Largest |a - b| over entries that are numbers in both; -1 when NaN-ness differs.
float max_diff(const std::vector<float>& a, const std::vector<float>& b) {
  if (a.size() != b.size()) return -1;
  float m = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    if (std::isnan(a[i]) != std::isnan(b[i])) return -1;
    if (!std::isnan(a[i])) m = std::max(m, std::fabs(a[i] - b[i]));
  }
  return m;
}

/// Skips the benchmark (with the reason) when `b` cannot run here.
bool unavailable(benchmark::State& state, Backend b) {
  if (b != Backend::Vulkan || vulkan_available()) return false;
  state.SkipWithError(vulkan_unavailable_reason().c_str());
  return true;
}

/// Times body() per iteration; for Vulkan also the kernel-only time (counter kernel_ms).
template <class Body>
void run_timed(benchmark::State& state, Backend b, size_t items, Body body) {
  const vulkan::KernelClock before = b == Backend::Vulkan ? vulkan::kernel_clock() : vulkan::KernelClock{};
  for (auto _ : state) body();
  if (b == Backend::Vulkan) {
    const vulkan::KernelClock after = vulkan::kernel_clock();
    state.counters["kernel_ms"] = benchmark::Counter(
        (after.kernel_ms - before.kernel_ms) / static_cast<double>(state.iterations()));
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * items));
}

void BM_mesh(benchmark::State& state, Backend b) {
  if (unavailable(state, b)) return;
  const Scan& s = scan_of_size(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const Exec exec{b, 0};
  const Mesh want = build_mesh(Exec{Backend::Serial, 1}, s);
  const Mesh got = build_mesh(exec, s);
  if (got.tri != want.tri || got.nbr != want.nbr) return state.SkipWithError("mesh differs from serial");
  run_timed(state, b, s.size(), [&] { benchmark::DoNotOptimize(build_mesh(exec, s)); });
}

void BM_normals(benchmark::State& state, Backend b, NormalMethod method) {
  if (unavailable(state, b)) return;
  const Scan& s = scan_of_size(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const Mesh& mesh = mesh_of(s);
  NormalParams p;
  p.method = method;
  const Exec exec{b, 0};
  const Normals want = estimate_normals(Exec{Backend::Serial, 1}, s, mesh, p);
  const Normals got = estimate_normals(exec, s, mesh, p);
  const float d = std::max(max_diff(got.n, want.n), max_diff(got.planarity, want.planarity));
  // 1e-4: stricter than the tests' kGpuNormalTol (5e-4, kernels/normals_compare.hpp), which
  // allows for real GPUs' sqrt and division; lavapipe gives 0 here (docs/kernels.md).
  if (d < 0 || d > 1e-4f) return state.SkipWithError("normals differ from serial");
  run_timed(state, b, s.size(), [&] { benchmark::DoNotOptimize(estimate_normals(exec, s, mesh, p)); });
}

void BM_point_keys(benchmark::State& state, Backend b) {
  if (unavailable(state, b)) return;
  const Scan& s = scan_of_size(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const OctreeGrid grid{0.05, 16};
  const Exec exec{b, 0};
  if (point_keys(exec, grid, s.xyz.data(), s.size()).code !=
      point_keys(Exec{Backend::Serial, 1}, grid, s.xyz.data(), s.size()).code)
    return state.SkipWithError("point keys differ from serial");
  run_timed(state, b, s.size(),
            [&] { benchmark::DoNotOptimize(point_keys(exec, grid, s.xyz.data(), s.size())); });
}

void BM_ray_keys(benchmark::State& state, Backend b) {
  if (unavailable(state, b)) return;
  const Scan& s = scan_of_size(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const OctreeGrid grid{0.1, 16};
  Rays rays;
  rays.ends = s.xyz.data();
  rays.count = s.size();
  const Exec exec{b, 0};
  try {
    const RayKeys got = ray_keys(exec, grid, rays);
    const RayKeys want = ray_keys(Exec{Backend::Tbb, 0}, grid, rays);
    if (got.free != want.free || got.occupied != want.occupied)
      return state.SkipWithError("ray keys differ from TBB");
  } catch (const Error& e) {  // e.g. more cells than one storage buffer holds
    return state.SkipWithError(e.what());
  }
  run_timed(state, b, s.size(), [&] { benchmark::DoNotOptimize(ray_keys(exec, grid, rays)); });
}

/// Ray keys up to 480x640, whose crossed cells (147 MB of codes at 0.1 m) exceed lavapipe's
/// maxStorageBufferRange (128 MiB): the write pass runs in chunks of rays that fit one buffer
/// (kernels/vulkan/octree_keys.cpp). 1024x2048 (~1.2 GB of cells) is left out.
void ray_sizes(benchmark::internal::Benchmark* b) {
  for (int k = 0; k < 3; ++k) b->Args({kSizes[k][0], kSizes[k][1]});
  b->Unit(benchmark::kMillisecond)->UseRealTime();
}

void BM_empty_dispatch(benchmark::State& state) {
  if (unavailable(state, Backend::Vulkan)) return;
  run_timed(state, Backend::Vulkan, 1, [] { vulkan::dispatch("vk_empty", {}, nullptr, 0, 1); });
}

void sizes(benchmark::internal::Benchmark* b) {
  for (const auto& s : kSizes) b->Args({s[0], s[1]});
  b->Unit(benchmark::kMillisecond)->UseRealTime();
}

BENCHMARK(BM_empty_dispatch)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_mesh, tbb, Backend::Tbb)->Apply(sizes);
BENCHMARK_CAPTURE(BM_mesh, vulkan, Backend::Vulkan)->Apply(sizes);
BENCHMARK_CAPTURE(BM_normals, triangle_tbb, Backend::Tbb, NormalMethod::Triangle)->Apply(sizes);
BENCHMARK_CAPTURE(BM_normals, triangle_vulkan, Backend::Vulkan, NormalMethod::Triangle)->Apply(sizes);
BENCHMARK_CAPTURE(BM_normals, pca_tbb, Backend::Tbb, NormalMethod::Pca)->Apply(sizes);
BENCHMARK_CAPTURE(BM_normals, pca_vulkan, Backend::Vulkan, NormalMethod::Pca)->Apply(sizes);
BENCHMARK_CAPTURE(BM_point_keys, tbb, Backend::Tbb)->Apply(sizes);
BENCHMARK_CAPTURE(BM_point_keys, vulkan, Backend::Vulkan)->Apply(sizes);
BENCHMARK_CAPTURE(BM_ray_keys, tbb, Backend::Tbb)->Apply(ray_sizes);
BENCHMARK_CAPTURE(BM_ray_keys, vulkan, Backend::Vulkan)->Apply(ray_sizes);

/// Console output as usual, plus a summary table of medians (or single runs) with the
/// Vulkan / TBB ratios.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      if (r.error_occurred || (r.run_type == Run::RT_Aggregate && r.aggregate_name != "median")) continue;
      const std::string name = r.run_name.str();  // e.g. BM_mesh/vulkan/181/361/real_time
      Entry& e = entries_[name];
      e.ms = r.GetAdjustedRealTime();
      auto k = r.counters.find("kernel_ms");
      e.kernel_ms = k == r.counters.end() ? NAN : static_cast<double>(k->second);
    }
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    std::printf("\n%-26s %-10s %10s %12s %12s %10s %10s\n", "kernel", "size", "tbb_ms",
                "vk_e2e_ms", "vk_kernel_ms", "e2e/tbb", "kern/tbb");
    for (const auto& [name, e] : entries_) {
      const size_t at = name.find("vulkan");
      if (at == std::string::npos || name.rfind("BM_empty", 0) == 0) continue;
      std::string tbb = name;
      tbb.replace(at, 6, "tbb");
      auto t = entries_.find(tbb);
      if (t == entries_.end()) continue;
      // "BM_normals/pca_vulkan/181/361/real_time" -> kernel "normals/pca", size "181x361".
      std::string kernel = name.substr(3, at - 3);
      while (!kernel.empty() && (kernel.back() == '_' || kernel.back() == '/')) kernel.pop_back();
      std::string size = name.substr(at + 7);
      size = size.substr(0, size.find("/real_time"));
      if (size.find('/') != std::string::npos) size[size.find('/')] = 'x';
      std::printf("%-26s %-10s %10.3f %12.3f %12.3f %10.2f %10.2f\n", kernel.c_str(), size.c_str(),
                  t->second.ms, e.ms, e.kernel_ms, e.ms / t->second.ms, e.kernel_ms / t->second.ms);
    }
    auto empty = entries_.find("BM_empty_dispatch/real_time");
    if (empty != entries_.end())
      std::printf("empty dispatch: %.3f ms end to end, %.4f ms kernel\n", empty->second.ms,
                  empty->second.kernel_ms);
    std::printf("device: %s\n", vulkan_status().c_str());
  }

 private:
  struct Entry {
    double ms = 0, kernel_ms = 0;
  };
  std::map<std::string, Entry> entries_;
};

}  // namespace
}  // namespace dualmap

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  dualmap::RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
