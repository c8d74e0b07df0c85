// dualmap bench: the kernels and the pipeline on every back-end and size, checked against
// serial, as a table, JSON and a bar chart (docs/bench.md).
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "host/batch/malloc_tuning.hpp"
#include "host/bench/run_bench.hpp"
#include "host/core/error.hpp"
#include "tools/dualmap/commands.hpp"

namespace dualmap::cli {

namespace {

struct BenchArgs {
  std::string sizes, json, plot, perturb;
  std::vector<std::string> backends;
  int repetitions = 5;
  bool kernels_only = false;
  int threads = 0;
};

void run_bench_command(const BenchArgs& a) {
  bench::BenchConfig config;  // everything checked before any work
  if (!a.sizes.empty()) config.sizes = bench::parse_sizes(a.sizes);
  config.repetitions = a.repetitions;
  if (config.repetitions < 1)
    throw Error("--repetitions", "must be at least 1 (got " + std::to_string(a.repetitions) + ")");
  config.kernels_only = a.kernels_only;
  config.threads = a.threads;
  for (const std::string& b : a.backends) config.backends.push_back(parse_backend(b));
  if (!a.perturb.empty()) config.perturb = parse_backend(a.perturb);
  config.progress = stderr;

  // The allocator settings `dualmap batch` runs with (host/batch/malloc_tuning.hpp): a stage's
  // fresh outputs reuse the previous call's freed pages instead of faulting in new ones, as in
  // a pipeline processing scan after scan (docs/bench.md, "Timing").
  batch::keep_freed_memory_for_reuse();
  const bench::BenchReport rep = bench::run_bench(config);
  std::printf("dualmap bench: %d threads, %d repetitions (median), load %s\n", rep.threads,
              rep.repetitions, rep.load.c_str());
  std::printf("vulkan: %s\n", rep.vulkan_device.c_str());
  std::printf("vs serial = serial median / this median (> 1: faster than serial)\n\n%s",
              bench::format_table(rep).c_str());
  if (!a.json.empty()) {
    bench::write_bench_json(a.json, rep);
    std::printf("wrote %s\n", a.json.c_str());
  }
  if (!a.plot.empty()) {
    bench::write_bench_plot(a.plot, rep);
    std::printf("wrote %s\n", a.plot.c_str());
  }
  std::fflush(stdout);
  if (rep.mismatches > 0)
    throw Error("bench", std::to_string(rep.mismatches) +
                             " results differ from the serial back-end (MISMATCH lines above)");
}

}  // namespace

void add_bench_command(CLI::App& app) {
  CLI::App* sub = app.add_subcommand(
      "bench",
      "Benchmark the kernels and the pipeline on every back-end (serial, tbb, openmp, vulkan\n"
      "when a device exists) and scan size, check every result against serial, and print\n"
      "median ms, Mpts/s and the speed-up over serial (see docs/bench.md)");
  auto a = std::make_shared<BenchArgs>();
  sub->add_option("--sizes", a->sizes,
                  "Comma-separated ROWSxCOLS (default 181x361,226x360,480x640,1024x2048)");
  sub->add_option("--repetitions", a->repetitions, "Timed runs per cell (median reported)")
      ->capture_default_str();
  sub->add_flag("--kernels", a->kernels_only, "Kernels only (no pipeline stages)");
  sub->add_option("--backend", a->backends,
                  "Back-ends to run (repeatable; default: every available one; serial is always "
                  "run as the reference)")
      ->check(CLI::IsMember({"serial", "tbb", "openmp", "omp", "vulkan"}));
  sub->add_option("--threads", a->threads, "CPU threads of tbb and openmp (0 = all cores)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1024));
  sub->add_option("--json", a->json, "Also write the results as JSON to FILE");
  sub->add_option("--plot", a->plot, "Also draw a bar chart (PNG) to FILE");
  // Test hook (tests/bench_cli_test.cpp): alters one back-end's outputs to prove mismatches are
  // caught. Not shown in --help.
  sub->add_option("--perturb-for-test", a->perturb)->group("");
  sub->callback([a] { run_bench_command(*a); });
}

}  // namespace dualmap::cli
