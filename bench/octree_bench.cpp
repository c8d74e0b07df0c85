// The occupancy octree beside OctoMap, same run, same scan: a 181 x 361 (65k-ray) room scan at
// 5 cm. Bars (2 cores): free-space insertion >= 20x faster than OcTree::insertPointCloud;
// points-only insertion >= 30 M points/s; random find <= 40 ns; memory per leaf below OctoMap's.
// Before timing, our cells are checked against OctoMap's computeUpdate.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <random>
#include <stdexcept>

#include "host/octree/insert.hpp"
#include "tests/octree_room.hpp"

#ifdef DUALMAP_HAVE_OCTOMAP
#include <octomap/octomap.h>
#endif

namespace {

using namespace dualmap;

const double kOrigin[3] = {0.2, -0.3, 1.1};
constexpr double kRes = 0.05;
constexpr double kMaxRange = 8.0;  // SICK LMS 200's 8 m mode: window beams carve to 8 m

const std::vector<float>& scan() {
  static const std::vector<float> xyz = test::room_scan(181, 361, kOrigin);
  return xyz;
}

Rays scan_rays() {
  Rays rays;
  rays.ends = scan().data();
  rays.count = scan().size() / 3;
  for (int a = 0; a < 3; ++a) rays.origin[a] = static_cast<float>(kOrigin[a]);
  return rays;
}

Exec exec_of(const benchmark::State& state) {
  return Exec{static_cast<Backend>(state.range(0)), static_cast<int>(state.range(1))};
}

void BM_OursInsertFreeSpace(benchmark::State& state) {
  const Exec exec = exec_of(state);
  size_t leaves = 0, bytes = 0;
  for (auto _ : state) {
    Octree tree(OctreeGrid{kRes, 16});
    insert_rays(exec, tree, scan_rays(), kMaxRange);
    leaves = tree.leaf_count();
    bytes = tree.memory_bytes();
    benchmark::DoNotOptimize(leaves);
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * scan_rays().count));
  state.counters["leaves"] = static_cast<double>(leaves);
  state.counters["bytes_per_leaf"] = static_cast<double>(bytes) / static_cast<double>(leaves);
  state.SetLabel(backend_name(exec.backend));
}

void BM_OursInsertPoints(benchmark::State& state) {
  const Exec exec = exec_of(state);
  for (auto _ : state) {
    Octree tree(OctreeGrid{kRes, 16});
    insert_points(exec, tree, scan().data(), scan().size() / 3);
    benchmark::DoNotOptimize(tree.leaf_count());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * scan().size() / 3));
  state.SetLabel(backend_name(exec.backend));
}

/// Probe keys for find: half random occupied cells of the carved tree, half random cells of the
/// scan's box that are not in the tree (misses), shuffled.
std::vector<uint64_t> probe_codes(size_t n) {
  Octree tree(OctreeGrid{kRes, 16});
  insert_rays(Exec{Backend::Serial, 1}, tree, scan_rays(), kMaxRange);
  std::vector<uint64_t> occupied;
  tree.for_each_leaf([&](uint64_t c, uint32_t leaf) {
    if (tree.occupied(leaf)) occupied.push_back(c);
  });
  std::mt19937 rng(1);
  auto r = [&](uint32_t m) { return static_cast<uint32_t>(rng() % m); };
  std::vector<uint64_t> codes;
  while (codes.size() < n / 2) codes.push_back(occupied[r(static_cast<uint32_t>(occupied.size()))]);
  while (codes.size() < n) {
    const uint32_t key[3] = {32768 - 70 + r(240), 32768 - 60 + r(120), 32768 - 10 + r(90)};
    const uint64_t c = octree_keys::morton_encode(key);
    if (tree.find_code_descent(c) == Octree::kNone) codes.push_back(c);
  }
  std::shuffle(codes.begin(), codes.end(), rng);
  return codes;
}

/// Random finds of the room's keys (half of them in the tree) through kFind, one of Octree's
/// lookups by Morton code (a template argument: the call inlines as a direct one would).
template <uint32_t (Octree::*kFind)(uint64_t) const>
void run_finds(benchmark::State& state) {
  Octree tree(OctreeGrid{kRes, 16});
  insert_rays(Exec{Backend::Tbb, 2}, tree, scan_rays(), kMaxRange);
  const auto codes = probe_codes(1 << 16);
  size_t i = 0, found = 0;
  for (auto _ : state) {
    found += (tree.*kFind)(codes[i++ & 0xffff]) != Octree::kNone;
  }
  benchmark::DoNotOptimize(found);
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
  state.counters["hit_fraction"] = 0.5;
}

/// find_code: the level index's hash probe on the code's prefix, then a few child lookups.
void BM_OursFind(benchmark::State& state) { run_finds<&Octree::find_code>(state); }

/// The paper's L-step descent from the root, on the same keys.
void BM_OursFindDescent(benchmark::State& state) {
  run_finds<&Octree::find_code_descent>(state);
}

#ifdef DUALMAP_HAVE_OCTOMAP
octomap::Pointcloud cloud() {
  octomap::Pointcloud pc;
  const auto& xyz = scan();
  for (size_t i = 0; i + 2 < xyz.size(); i += 3) pc.push_back(xyz[i], xyz[i + 1], xyz[i + 2]);
  return pc;
}

octomap::point3d origin3d() {
  return octomap::point3d(static_cast<float>(kOrigin[0]), static_cast<float>(kOrigin[1]),
                          static_cast<float>(kOrigin[2]));
}

void check_same_cells() {
  octomap::OcTree octo(kRes);
  octomap::KeySet free_cells, occupied_cells;
  octo.computeUpdate(cloud(), origin3d(), free_cells, occupied_cells, kMaxRange);
  const RayKeys ours = ray_keys(Exec{Backend::Tbb, 2}, OctreeGrid{kRes, 16}, scan_rays(), kMaxRange);
  if (ours.free.size() != free_cells.size() || ours.occupied.size() != occupied_cells.size())
    throw std::runtime_error("our cells differ from OctoMap's");
  for (const auto& k : free_cells) {
    const uint32_t key[3] = {k[0], k[1], k[2]};
    if (!std::binary_search(ours.free.begin(), ours.free.end(), octree_keys::morton_encode(key)))
      throw std::runtime_error("a free cell of OctoMap is missing");
  }
}

void BM_OctoMapInsertPointCloud(benchmark::State& state) {
  static bool checked = (check_same_cells(), true);
  benchmark::DoNotOptimize(checked);
  const octomap::Pointcloud pc = cloud();
  size_t leaves = 0, bytes = 0, cells = 0;
  for (auto _ : state) {
    octomap::OcTree octo(kRes);
    octo.insertPointCloud(pc, origin3d(), kMaxRange);
    leaves = octo.getNumLeafNodes();
    bytes = octo.memoryUsage();
    cells = 0;
    for (auto it = octo.begin_leafs(), end = octo.end_leafs(); it != end; ++it)
      cells += size_t{1} << (3 * (16 - it.getDepth()));
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * pc.size()));
  state.counters["leaves"] = static_cast<double>(leaves);
  state.counters["bytes_per_leaf"] = static_cast<double>(bytes) / static_cast<double>(leaves);
  state.counters["bytes_per_cell"] = static_cast<double>(bytes) / static_cast<double>(cells);
  state.counters["bytes"] = static_cast<double>(bytes);
}

void BM_OctoMapFind(benchmark::State& state) {
  octomap::OcTree octo(kRes);
  octo.insertPointCloud(cloud(), origin3d(), kMaxRange);
  const auto codes = probe_codes(1 << 16);
  std::vector<octomap::OcTreeKey> keys;
  for (uint64_t c : codes) {
    uint32_t k[3];
    octree_keys::morton_decode(c, k);
    keys.emplace_back(k[0], k[1], k[2]);
  }
  size_t i = 0, found = 0;
  for (auto _ : state) found += octo.search(keys[i++ & 0xffff]) != nullptr;
  benchmark::DoNotOptimize(found);
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}

BENCHMARK(BM_OctoMapInsertPointCloud)->Unit(benchmark::kMillisecond)->MinTime(2.0)->MeasureProcessCPUTime();
BENCHMARK(BM_OctoMapFind)->Unit(benchmark::kNanosecond);
#endif

constexpr int kSerial = static_cast<int>(Backend::Serial);
constexpr int kTbb = static_cast<int>(Backend::Tbb);
constexpr int kOmp = static_cast<int>(Backend::OpenMP);

BENCHMARK(BM_OursInsertFreeSpace)
    ->Args({kSerial, 1})->Args({kTbb, 2})->Args({kOmp, 2})->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();  // CPU time of every thread, not only the caller's
BENCHMARK(BM_OursInsertPoints)
    ->Args({kSerial, 1})->Args({kTbb, 2})->Args({kOmp, 2})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_OursFind)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_OursFindDescent)->Unit(benchmark::kNanosecond);

}  // namespace

BENCHMARK_MAIN();
