// Kernels x back-ends x scan sizes, in million points per second (items_per_second / 1e6),
// beside a memcpy of the bytes each kernel reads (bandwidth reference). Every benchmark first
// checks its result against the Serial back-end (bit for bit) and skips with an error on any
// difference. Scene: a SICK-like spherical grid (elevation +-45 deg, azimuth +-90 deg) inside
// an 8 x 6 x 3 m room with a box obstacle (depth jumps), 5 mm Gaussian range noise.
// Run: ./build/bench/bench_kernels --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// (docs/kernels.md lists the bars and the numbers measured here).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <functional>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "host/bench/run_bench.hpp"
#include "host/core/plane.hpp"
#include "host/vk/available.hpp"
#include "kernels/grid_loop.hpp"
#include "kernels/mesh.hpp"
#include "kernels/normals.hpp"
#include "kernels/normals_compare.hpp"
#include "kernels/planarity.hpp"
#include "kernels/points.hpp"
#if DUALMAP_HAVE_VULKAN
#include "kernels/vulkan/dispatch.hpp"
#endif

namespace dualmap {
namespace {

constexpr int kSizes[][2] = {{181, 361}, {226, 360}, {480, 640}, {1024, 2048}};
constexpr int kThreads = 2;  // the machine's cores

/// The benchmark scene of one size: ranges + beams, xyz, labels (faces) and their planes.
struct BenchScene {
  Scan scan;        // xyz + range + beams
  Mesh mesh;
  Normals normals;  // PCA
  std::vector<int32_t> label;
  std::vector<Plane> planes;
};

double room_hit(const double d[3], int* face) {
  const double lo[3] = {-3.0, -3.0, -1.2}, hi[3] = {5.0, 3.0, 1.8};
  double best = 1e300;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-12) continue;
    const double t = (d[k] > 0 ? hi[k] : lo[k]) / d[k];
    if (t < best) {
      best = t;
      *face = 1 + 2 * k + (d[k] > 0);
    }
  }
  // Box obstacle [1.5, 2.5] x [-0.5, 0.5] x [-1.2, 0.0]: slab test.
  const double blo[3] = {1.5, -0.5, -1.2}, bhi[3] = {2.5, 0.5, 0.0};
  double t0 = 0, t1 = 1e300;
  int f = -1;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-12) {
      if (0 < blo[k] || 0 > bhi[k]) return best;
      continue;
    }
    double a = blo[k] / d[k], b = bhi[k] / d[k];
    int fa = 7 + 2 * k, fb = 8 + 2 * k;
    if (a > b) {
      std::swap(a, b);
      std::swap(fa, fb);
    }
    if (a > t0) {
      t0 = a;
      f = fa;
    }
    t1 = std::min(t1, b);
  }
  if (t0 <= t1 && t0 > 0 && t0 < best) {
    *face = f;
    return t0;
  }
  return best;
}

BenchScene make_scene(int rows, int cols) {
  BenchScene b;
  Scan& s = b.scan;
  s.resize(rows, cols);
  s.range.assign(s.size(), 0.0f);
  s.beams.axis_offset = 0.0f;
  for (int c = 0; c < cols; ++c)
    s.beams.beam_angle.push_back(float((-90.0 + 180.0 * c / (cols - 1)) * M_PI / 180.0));
  for (int r = 0; r < rows; ++r)
    s.beams.tilt_angle.push_back(float((-45.0 + 90.0 * r / (rows - 1)) * M_PI / 180.0));
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.005);
  std::vector<int32_t> face(s.size(), 0);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const double t = s.beams.tilt_angle[r], be = s.beams.beam_angle[c];
      const double d[3] = {std::cos(t) * std::cos(be), std::sin(be), std::sin(t) * std::cos(be)};
      const size_t i = size_t(r) * cols + c;
      s.range[i] = float(room_hit(d, &face[i]) + noise(rng));
    }
  s.xyz = points_from_ranges(Exec{Backend::Tbb, kThreads}, s);
  std::map<int, int> dense;
  std::vector<PlaneMoments> mom;
  b.label.assign(s.size(), 0);
  for (size_t i = 0; i < s.size(); ++i) {
    if (!s.valid(i)) continue;
    auto [it, fresh] = dense.emplace(face[i], int(dense.size()) + 1);
    if (fresh) mom.emplace_back();
    b.label[i] = it->second;
    mom[it->second - 1].add(s.point(i).cast<double>());
  }
  for (const PlaneMoments& m : mom) b.planes.push_back(fit_plane(m, -m.centroid()).plane);
  b.mesh = build_mesh(Exec{Backend::Tbb, kThreads}, s);
  b.normals = estimate_normals(Exec{Backend::Tbb, kThreads}, s, b.mesh);
  return b;
}

const BenchScene& scene(int size_index) {
  static std::map<int, BenchScene> cache;
  auto it = cache.find(size_index);
  if (it == cache.end())
    it = cache.emplace(size_index, make_scene(kSizes[size_index][0], kSizes[size_index][1])).first;
  return it->second;
}

/// One kernel: runs on exec and returns its output bytes (for the Serial comparison).
struct Kernel {
  const char* name;
  size_t read_bytes_per_point;  // what the memcpy reference copies
  std::function<std::vector<uint8_t>(const Exec&, const BenchScene&, bool)> run;  // bool: want bytes
  bool float_output = false;    // Normals bytes: Vulkan compared by compare_normals
};

/// Same outputs: bytes equal, or for the normals kernels on Vulkan compare_normals with
/// kGpuNormalTol (kernels/normals_compare.hpp: NaN where Serial has NaN, every float within
/// the tolerance, grazing normals up to sign). Normals bytes are n (3 per point), then
/// planarity (1 per point).
bool same_result(const Scan& scan, const std::vector<uint8_t>& got,
                 const std::vector<uint8_t>& ref, bool normals, NormalsAgreement* agreement) {
  if (got == ref) return true;
  if (!normals || got.size() != ref.size() || got.size() != 16 * scan.size()) return false;
  auto unpack = [&](const std::vector<uint8_t>& b) {
    Normals n;
    n.n.resize(3 * scan.size());
    n.planarity.resize(scan.size());
    std::memcpy(n.n.data(), b.data(), 12 * scan.size());
    std::memcpy(n.planarity.data(), b.data() + 12 * scan.size(), 4 * scan.size());
    return n;
  };
  *agreement = compare_normals(scan, unpack(ref), unpack(got), kGpuNormalTol);
  return agreement->mismatch.empty();
}

template <class T>
std::vector<uint8_t> bytes_of(const std::vector<T>& v) {
  std::vector<uint8_t> b(v.size() * sizeof(T));
  if (!v.empty()) std::memcpy(b.data(), v.data(), b.size());
  return b;
}

std::vector<uint8_t> bytes_of(const Normals& n) {
  std::vector<uint8_t> b = bytes_of(n.n), p = bytes_of(n.planarity);
  b.insert(b.end(), p.begin(), p.end());
  return b;
}

/// The result's bytes for the check (want), or nothing in the timed loop (no copy timed).
template <class T>
std::vector<uint8_t> keep(const T& result, bool want) {
  if (want) return bytes_of(result);
  benchmark::DoNotOptimize(&result);
  return {};
}

NormalParams method(NormalMethod m) {
  NormalParams p;
  p.method = m;
  return p;
}

const std::vector<Kernel>& kernels() {
  static const std::vector<Kernel> k = {
      {"points", 4, [](const Exec& e, const BenchScene& b, bool want) {
         return keep(points_from_ranges(e, b.scan), want);
       }},
      {"mesh", 12, [](const Exec& e, const BenchScene& b, bool want) {
         const Mesh m = build_mesh(e, b.scan);
         benchmark::DoNotOptimize(m.tri.data());
         if (!want) return std::vector<uint8_t>{};
         std::vector<uint8_t> out = m.tri;
         out.insert(out.end(), m.nbr.begin(), m.nbr.end());
         return out;
       }},
      {"normals_triangle", 14, [](const Exec& e, const BenchScene& b, bool want) {
         return keep(estimate_normals(e, b.scan, b.mesh, method(NormalMethod::Triangle)), want);
       }, true},
      {"normals_triangle_reused", 14, [](const Exec& e, const BenchScene& b, bool want) {
         // The same kernel into one Normals kept across iterations (estimate_normals_into), as
         // a pipeline processing scan after scan does: no allocation, zero fill or page fault
         // is timed. This is the row to compare with memcpy_14B, whose destination is also
         // allocated and touched once before the timed loop. Traffic per point: the kernel
         // reads 13 bytes (xyz, tri) and writes 16 (normal, planarity), memcpy_14B reads 14
         // and writes 14. normals_triangle above allocates fresh outputs on every call.
         static Normals n;
         estimate_normals_into(e, b.scan, b.mesh, method(NormalMethod::Triangle), n);
         return keep(n, want);
       }, true},
      {"normals_pca5", 14, [](const Exec& e, const BenchScene& b, bool want) {
         return keep(estimate_normals(e, b.scan, b.mesh, method(NormalMethod::Pca)), want);
       }, true},
      {"mesh+normals_triangle", 12, [](const Exec& e, const BenchScene& b, bool want) {
         const Mesh m = build_mesh(e, b.scan);
         return keep(estimate_normals(e, b.scan, m, method(NormalMethod::Triangle)), want);
       }, true},
      {"mesh+normals_triangle_fused", 12, [](const Exec& e, const BenchScene& b, bool want) {
         // One pass (build_mesh_and_normals) into objects reused across calls, as a pipeline
         // processing scan after scan would.
         static Mesh m;
         static Normals n;
         build_mesh_and_normals(e, b.scan, MeshParams{}, m, n);
         return keep(n, want);
       }, true},
      {"mesh+normals_pca5", 12, [](const Exec& e, const BenchScene& b, bool want) {
         const Mesh m = build_mesh(e, b.scan);
         return keep(estimate_normals(e, b.scan, m, method(NormalMethod::Pca)), want);
       }, true},
      {"planarity_relabel", 29, [](const Exec& e, const BenchScene& b, bool want) {
         return keep(label_by_adjacent_planes(e, b.scan, b.mesh, b.normals, b.label, b.planes),
                     want);
       }},
      {"planarity_classify", 28, [](const Exec& e, const BenchScene& b, bool want) {
         return keep(classify_planar(e, b.scan, b.normals, b.label, b.planes), want);
       }},
  };
  return k;
}

void run_kernel(benchmark::State& state, const Kernel& k, Backend backend, int size_index) {
  const BenchScene& b = scene(size_index);
  const Exec exec{backend, backend == Backend::Serial ? 1 : kThreads};
  // Check before timing: same bytes as Serial, and not a trivial result.
  const std::vector<uint8_t> ref = k.run(Exec{Backend::Serial, 1}, b, true);
  const std::vector<uint8_t> got = k.run(exec, b, true);
  NormalsAgreement agreement;
  const bool normals_on_gpu = k.float_output && backend == Backend::Vulkan;
  if (!same_result(b.scan, got, ref, normals_on_gpu, &agreement)) {
    state.SkipWithError("result differs from the Serial back-end");
    return;
  }
  if (normals_on_gpu) {  // measured, for the tolerance in docs/kernels.md
    state.counters["max_diff"] = agreement.max_diff;
    state.counters["sign_free"] = static_cast<double>(agreement.sign_free);
  }
  if (b.mesh.triangle_count() < b.scan.size()) {
    state.SkipWithError("scene meshed badly");
    return;
  }
#if DUALMAP_HAVE_VULKAN
  const vulkan::KernelClock before = vulkan::kernel_clock();
#endif
  for (auto _ : state) {
    std::vector<uint8_t> out = k.run(exec, b, false);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
#if DUALMAP_HAVE_VULKAN
  if (backend == Backend::Vulkan) {
    // Device time between the timestamps around the dispatches (kernel only), per iteration;
    // the benchmark's own time is end to end (upload, dispatch, download).
    const vulkan::KernelClock after = vulkan::kernel_clock();
    state.counters["kernel_us"] =
        1e3 * (after.kernel_ms - before.kernel_ms) / double(state.iterations());
  }
#endif
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(b.scan.size()));
  state.counters["Mpts/s"] =
      benchmark::Counter(double(b.scan.size()) * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
}

/// memcpy of `bytes_per_point` x points, single thread or split over kThreads with TBB.
void run_memcpy(benchmark::State& state, size_t bytes_per_point, int size_index, bool parallel) {
  const size_t n = size_t(kSizes[size_index][0]) * kSizes[size_index][1];
  const size_t bytes = n * bytes_per_point;
  std::vector<uint8_t> src(bytes, 1), dst(bytes, 0);
  const Exec exec{Backend::Tbb, kThreads};
  auto copy = [&] {
    if (!parallel) {
      std::memcpy(dst.data(), src.data(), bytes);
      return;
    }
    const size_t chunk = (bytes + 63) / 64;
    parallel_for(exec, 64, [&](size_t k) {
      const size_t b = k * chunk, e = std::min(bytes, b + chunk);
      if (b < e) std::memcpy(dst.data() + b, src.data() + b, e - b);
    });
  };
  copy();
  if (std::memcmp(dst.data(), src.data(), bytes) != 0) {
    state.SkipWithError("memcpy check failed");
    return;
  }
  for (auto _ : state) {
    copy();
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(n));
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(bytes));
  state.counters["Mpts/s"] =
      benchmark::Counter(double(n) * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
}

/// A fixed amount of arithmetic per row (a dependent chain, no memory traffic): the work of
/// spin_blocks.
double spin_rows(int r0, int r1, double x) {
  for (int r = r0; r < r1; ++r)
    for (int i = 0; i < 256; ++i) x = x * 0.999999 + 1e-7;
  return x;
}

/// Arithmetic per row like spin_rows (about half its time) but bound by floating-point
/// throughput, not latency: 64 independent chains, so one thread keeps the core's FP units
/// busy. If the two threads' CPUs share those units (SMT siblings on the host), two
/// threads gain little here while spin_rows still scales.
float spin_rows_fp(int r0, int r1, float* acc) {
  for (int r = r0; r < r1; ++r)
    for (int i = 0; i < 64; ++i)
      for (int k = 0; k < 64; ++k) acc[k] = acc[k] * 0.999999f + 1e-7f;
  float x = 0.0f;
  for (int k = 0; k < 64; ++k) x += acc[k];
  return x;
}

/// The cost of a parallel call apart from memory: for_each_row_block over the grid of
/// `size_index` (the same blocks as the row kernels: 4 on 2 threads at 181x361) with a body
/// of pure arithmetic, the same per row on every back-end (spin_rows). Serial time / back-end
/// time is the best ratio a kernel with that block split can reach; the shortfall of the
/// kernels' ratio beyond it comes from memory and caches. The CPU counterpart of
/// bench_vulkan's BM_empty_dispatch.
void run_spin_blocks(benchmark::State& state, Backend backend, int size_index, bool fp) {
  const int rows = kSizes[size_index][0], cols = kSizes[size_index][1];
  const Exec exec{backend, backend == Backend::Serial ? 1 : kThreads};
  std::vector<int> seen(static_cast<size_t>(rows), 0);
  detail::for_each_row_block(exec, rows, cols, [&](int r0, int r1) {
    for (int r = r0; r < r1; ++r) ++seen[static_cast<size_t>(r)];
  });
  for (int v : seen)
    if (v != 1) {
      state.SkipWithError("row blocks do not cover every row once");
      return;
    }
  std::vector<double> sink(static_cast<size_t>(rows), 0.0);
  int blocks = 0;
  for (auto _ : state) {
    std::atomic<int> n{0};
    detail::for_each_row_block(exec, rows, cols, [&](int r0, int r1) {
      if (fp) {
        float acc[64];
        for (int k = 0; k < 64; ++k) acc[k] = 1.0f + 0.01f * static_cast<float>(k);
        sink[static_cast<size_t>(r0)] = spin_rows_fp(r0, r1, acc);
      } else {
        sink[static_cast<size_t>(r0)] = spin_rows(r0, r1, 1.0);
      }
      n.fetch_add(1, std::memory_order_relaxed);
    });
    blocks = n.load();
    benchmark::DoNotOptimize(sink.data());
  }
  state.counters["blocks"] = blocks;
}

/// The two normals bars (TBB at least 1.7x serial, within 3x of memcpy) from interleaved
/// calls: every iteration times normals_triangle_reused on Serial, on TBB and memcpy_14B/serial
/// back to back (the order reversed every other iteration; each timed call right after an
/// untimed one of its own, so its data is as warm as in the separate rows), so each ratio
/// compares calls made within a millisecond of each other. This VM's speed changes over
/// seconds, and not alike for one CPU and for two: in one process, repetition by repetition,
/// serial 181x361 ran either ~82 or ~110 us and TBB either ~50 or ~60 us, the two switching
/// independently (docs/kernels.md). The separate rows, seconds to minutes apart, mix those
/// states in their ratios; each iteration here takes its ratio in one. Counters are medians
/// over the iterations: `speedup` = serial / TBB time of the same iteration, `per_memcpy` =
/// TBB / memcpy time, and the three times (`serial_us`, `tbb_us`, `memcpy_us`). The outputs
/// are two Normals kept across iterations (as the reused row), checked equal before timing.
void run_paired_normals(benchmark::State& state, int size_index) {
  const BenchScene& b = scene(size_index);
  const Exec serial{Backend::Serial, 1}, tbb{Backend::Tbb, kThreads};
  const NormalParams prm = method(NormalMethod::Triangle);
  Normals out_serial, out_tbb;
  estimate_normals_into(serial, b.scan, b.mesh, prm, out_serial);
  estimate_normals_into(tbb, b.scan, b.mesh, prm, out_tbb);
  if (bytes_of(out_serial) != bytes_of(out_tbb)) {
    state.SkipWithError("TBB normals differ from the Serial back-end");
    return;
  }
  const size_t bytes = 14 * b.scan.size();
  std::vector<uint8_t> src(bytes, 1), dst(bytes, 0);
  std::memcpy(dst.data(), src.data(), bytes);
  using Clock = std::chrono::steady_clock;
  auto micros = [](auto&& call) {  // a warm-up call, then the timed one (as in the separate
    call();                         // rows, where every call follows one of its own)
    benchmark::ClobberMemory();
    const Clock::time_point t0 = Clock::now();
    call();
    benchmark::ClobberMemory();
    return std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
  };
  auto run_serial = [&] { estimate_normals_into(serial, b.scan, b.mesh, prm, out_serial); };
  auto run_tbb = [&] { estimate_normals_into(tbb, b.scan, b.mesh, prm, out_tbb); };
  auto run_memcpy = [&] { std::memcpy(dst.data(), src.data(), bytes); };
  std::vector<double> t_serial, t_tbb, t_memcpy, speedup, per_memcpy;
  bool reverse = false;
  for (auto _ : state) {
    double ts, tt, tm;
    if (!reverse) {
      ts = micros(run_serial), tt = micros(run_tbb), tm = micros(run_memcpy);
    } else {
      tm = micros(run_memcpy), tt = micros(run_tbb), ts = micros(run_serial);
    }
    reverse = !reverse;
    t_serial.push_back(ts), t_tbb.push_back(tt), t_memcpy.push_back(tm);
    speedup.push_back(ts / tt), per_memcpy.push_back(tt / tm);
    state.SetIterationTime(1e-6 * (ts + tt + tm));  // the timed calls only
  }
  benchmark::DoNotOptimize(out_serial.n.data());
  benchmark::DoNotOptimize(out_tbb.n.data());
  state.counters["speedup"] = bench::median(speedup);
  state.counters["per_memcpy"] = bench::median(per_memcpy);
  state.counters["serial_us"] = bench::median(t_serial);
  state.counters["tbb_us"] = bench::median(t_tbb);
  state.counters["memcpy_us"] = bench::median(t_memcpy);
}

void register_all() {
  std::vector<Backend> backends = {Backend::Serial, Backend::Tbb, Backend::OpenMP};
  if (vulkan_available()) backends.push_back(Backend::Vulkan);  // lavapipe here
  for (int si = 0; si < 4; ++si) {
    const std::string size = std::to_string(kSizes[si][0]) + "x" + std::to_string(kSizes[si][1]);
    for (const Kernel& k : kernels()) {
      for (Backend be : backends) {
        const std::string name = std::string(k.name) + "/" + backend_name(be) + "/" + size;
        benchmark::RegisterBenchmark(name.c_str(), [&k, be, si](benchmark::State& st) {
          run_kernel(st, k, be, si);
        })->UseRealTime()->Unit(benchmark::kMicrosecond);
      }
    }
    for (Backend be : {Backend::Serial, Backend::Tbb, Backend::OpenMP}) {
      for (bool fp : {false, true}) {
        const std::string name = std::string(fp ? "spin_fp_blocks/" : "spin_blocks/") +
                                 backend_name(be) + "/" + size;
        benchmark::RegisterBenchmark(name.c_str(), [be, si, fp](benchmark::State& st) {
          run_spin_blocks(st, be, si, fp);
        })->UseRealTime()->Unit(benchmark::kMicrosecond);
      }
    }
    benchmark::RegisterBenchmark(("paired_normals_triangle/" + size).c_str(),
                                 [si](benchmark::State& st) { run_paired_normals(st, si); })
        ->UseManualTime()->Unit(benchmark::kMicrosecond);
    for (size_t bpp : {size_t(12), size_t(14)}) {
      for (bool par : {false, true}) {
        const std::string name = "memcpy_" + std::to_string(bpp) + "B/" +
                                 (par ? "tbb" : "serial") + "/" + size;
        benchmark::RegisterBenchmark(name.c_str(), [bpp, si, par](benchmark::State& st) {
          run_memcpy(st, bpp, si, par);
        })->UseRealTime()->Unit(benchmark::kMicrosecond);
      }
    }
  }
}

}  // namespace
}  // namespace dualmap

int main(int argc, char** argv) {
  dualmap::register_all();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
