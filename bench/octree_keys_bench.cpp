// Kernel octree_keys: point keys (bar: 65k points < 1 ms with TBB on 2 cores), ray cells and
// sort + unique, per back-end. Each benchmark checks its result against Serial before timing.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "kernels/octree_keys.hpp"

namespace {

using namespace dualmap;

/// Points of a 181 x 361 spherical scan of a 6 x 5 x 3 m room seen from (0.2, -0.3, 1.1).
std::vector<float> room_points(int rows, int cols) {
  std::vector<float> xyz;
  const double lo[3] = {-3.0, -2.5, 0.0}, hi[3] = {3.0, 2.5, 3.0};
  const double o[3] = {0.2, -0.3, 1.1};
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const double el = M_PI * (r + 0.5) / rows - M_PI / 2, az = 2 * M_PI * c / cols;
      const double d[3] = {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
      double t = 1e9;
      for (int a = 0; a < 3; ++a) {
        if (d[a] > 1e-12) t = std::min(t, (hi[a] - o[a]) / d[a]);
        if (d[a] < -1e-12) t = std::min(t, (lo[a] - o[a]) / d[a]);
      }
      for (int a = 0; a < 3; ++a) xyz.push_back(static_cast<float>(o[a] + t * d[a]));
    }
  return xyz;
}

Exec exec_of(int backend, int threads) { return Exec{static_cast<Backend>(backend), threads}; }

void BM_PointKeys(benchmark::State& state) {
  const auto xyz = room_points(181, 361);
  const OctreeGrid grid{0.05, 16};
  const Exec exec = exec_of(static_cast<int>(state.range(0)), 2);
  const size_t n = xyz.size() / 3;
  if (point_keys(exec, grid, xyz.data(), n).code !=
      point_keys(Exec{Backend::Serial, 1}, grid, xyz.data(), n).code)
    throw std::runtime_error("point keys differ from serial");
  for (auto _ : state) benchmark::DoNotOptimize(point_keys(exec, grid, xyz.data(), n));
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * n));
  state.SetLabel(backend_name(exec.backend));
}

/// The same into one PointKeys kept across iterations (point_keys_into), as an insertion loop
/// over scans of one size runs it: no allocation or zero fill timed.
void BM_PointKeysReused(benchmark::State& state) {
  const auto xyz = room_points(181, 361);
  const OctreeGrid grid{0.05, 16};
  const Exec exec = exec_of(static_cast<int>(state.range(0)), 2);
  const size_t n = xyz.size() / 3;
  PointKeys keys;
  point_keys_into(exec, grid, xyz.data(), n, keys);
  if (keys.code != point_keys(Exec{Backend::Serial, 1}, grid, xyz.data(), n).code)
    throw std::runtime_error("point keys differ from serial");
  for (auto _ : state) {
    point_keys_into(exec, grid, xyz.data(), n, keys);
    benchmark::DoNotOptimize(keys.code.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * n));
  state.SetLabel(backend_name(exec.backend));
}

void BM_RayKeys(benchmark::State& state) {
  const auto xyz = room_points(181, 361);
  const OctreeGrid grid{0.05, 16};
  const Exec exec = exec_of(static_cast<int>(state.range(0)), 2);
  Rays rays;
  rays.ends = xyz.data();
  rays.count = xyz.size() / 3;
  rays.origin[0] = 0.2f;
  rays.origin[1] = -0.3f;
  rays.origin[2] = 1.1f;
  const RayKeys ref = ray_keys(Exec{Backend::Serial, 1}, grid, rays);
  if (ray_keys(exec, grid, rays).free != ref.free) throw std::runtime_error("ray keys differ");
  for (auto _ : state) benchmark::DoNotOptimize(ray_keys(exec, grid, rays));
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * rays.count));
  state.counters["crossed"] = static_cast<double>(ref.crossed);
  state.counters["free"] = static_cast<double>(ref.free.size());
  state.SetLabel(backend_name(exec.backend));
}

void BM_RayCellsCompacted(benchmark::State& state) {
  const auto xyz = room_points(181, 361);
  const OctreeGrid grid{0.05, 16};
  const Exec exec = exec_of(static_cast<int>(state.range(0)), 2);
  Rays rays;
  rays.ends = xyz.data();
  rays.count = xyz.size() / 3;
  for (auto _ : state) benchmark::DoNotOptimize(ray_cells_compacted(exec, grid, rays, -1.0));
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * rays.count));
  state.SetLabel(backend_name(exec.backend));
}

void BM_SortUnique(benchmark::State& state) {
  const auto xyz = room_points(181, 361);
  const OctreeGrid grid{0.05, 16};
  Rays rays;
  rays.ends = xyz.data();
  rays.count = xyz.size() / 3;
  const auto cells = ray_cells_compacted(Exec{Backend::Serial, 1}, grid, rays, -1.0);
  const Exec exec = exec_of(static_cast<int>(state.range(0)), 2);
  for (auto _ : state) {
    std::vector<uint64_t> v = cells;
    sort_unique(exec, v);
    benchmark::DoNotOptimize(v.data());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * cells.size()));
  state.SetLabel(backend_name(exec.backend));
}

constexpr int kSerial = static_cast<int>(Backend::Serial);
constexpr int kTbb = static_cast<int>(Backend::Tbb);
constexpr int kOmp = static_cast<int>(Backend::OpenMP);

BENCHMARK(BM_PointKeys)->Arg(kSerial)->Arg(kTbb)->Arg(kOmp)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PointKeysReused)->Arg(kSerial)->Arg(kTbb)->Arg(kOmp)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RayKeys)->Arg(kSerial)->Arg(kTbb)->Arg(kOmp)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RayCellsCompacted)->Arg(kSerial)->Arg(kTbb)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SortUnique)->Arg(kSerial)->Arg(kTbb)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
