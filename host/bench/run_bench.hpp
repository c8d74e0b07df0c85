#pragma once
// The `dualmap bench` engine: every stage (host/bench/bench_stages.hpp) on every back-end and
// size, checked against serial, timed (median of repetitions), and reported as a table, JSON
// and a bar chart (PNG).
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "host/bench/bench_stages.hpp"
#include "kernels/backend.hpp"

namespace dualmap::bench {

struct BenchConfig {
  std::vector<ScanSize> sizes = default_sizes();
  int repetitions = 5;                ///< timed runs per (size, stage, back-end), >= 1
  bool kernels_only = false;          ///< --kernels: skip the pipeline stages
  std::vector<Backend> backends;      ///< empty = every available one (vulkan when a device exists)
  int threads = 0;                    ///< CPU threads of the parallel back-ends (0 = all cores)
  /// Test hook: the outputs of this back-end are altered before the comparison, so the
  /// mismatch path can be exercised. Never set outside tests.
  std::optional<Backend> perturb;
  FILE* progress = nullptr;           ///< one line per size and stage; nullptr = silent
};

/// One (size, stage, back-end) cell of the table.
struct BenchRow {
  std::string size, stage, backend;
  bool kernel = true;
  size_t points = 0;           ///< rows x cols
  bool ran = false;            ///< false: not available on this back-end (see note)
  std::string note;            ///< why it did not run, or "reference" for serial
  double median_ms = 0.0, min_ms = 0.0;
  double mpts_per_s = 0.0;     ///< points / median time, millions per second
  double vs_serial = 0.0;      ///< serial median / this median (> 1: faster than serial)
  std::string mismatch;        ///< "" when the output equals serial's
};

struct BenchReport {
  std::vector<BenchRow> rows;
  std::vector<std::string> backends;  ///< in column order, serial first
  std::string vulkan_device;          ///< device name, or why Vulkan is not available
  int threads = 0;                    ///< resolved thread count of the parallel back-ends
  int repetitions = 0;
  std::string load;                   ///< /proc/loadavg at the start ("" when unreadable)
  size_t mismatches = 0;
};

/// The median of v (the mean of the two middle values when v has an even count; v not empty).
/// Also bench_kernels' (bench/kernels_bench.cpp).
double median(std::vector<double> v);

/// The back-ends to run: serial, tbb, openmp, and vulkan when vulkan_available().
std::vector<Backend> available_backends();

/// Runs everything. Throws Error("--repetitions", ...) for repetitions < 1, Error("--backend",
/// ...) when vulkan is asked for and no device exists; a stage that throws is recorded as a
/// mismatch with the error text.
BenchReport run_bench(const BenchConfig& config);

/// The table (size, stage, back-end: median ms, Mpts/s, x serial, check) as text.
std::string format_table(const BenchReport& report);

/// Writes the report as JSON, atomically: {"vulkan_device", "threads", "repetitions", "load",
/// "mismatches", "rows": [{size, stage, kind, backend, points, ran, note, median_ms, min_ms,
/// mpts_per_s, vs_serial, matches_serial, mismatch}]}. Throws Error(path, ...).
void write_bench_json(const std::string& path, const BenchReport& report);

/// Writes a bar chart: one panel per size, stages along x, one bar per back-end giving the
/// speed-up over serial, a dashed line at 1x. Throws Error(path, ...).
void write_bench_plot(const std::string& path, const BenchReport& report);

}  // namespace dualmap::bench
