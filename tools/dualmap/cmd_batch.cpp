// dualmap batch: segment (or map) many scans at full machine throughput (docs/batch.md).
#include <unistd.h>

#include <cctype>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "host/batch/batch_inputs.hpp"
#include "host/batch/interrupt.hpp"
#include "host/batch/malloc_tuning.hpp"
#include "host/batch/run_batch.hpp"
#include "host/core/error.hpp"
#include "host/pipeline/map_scan.hpp"
#include "host/pipeline/segment_scan.hpp"
#include "host/seg/methods.hpp"
#include "kernels/octree_keys.hpp"
#include "tools/dualmap/commands.hpp"
#include "tools/dualmap/pipeline_options.hpp"

namespace dualmap::cli {

namespace {

namespace fs = std::filesystem;

std::string lower_ext(const std::string& path) {
  std::string e = fs::path(path).extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

struct BatchArgs {
  std::vector<std::string> inputs;
  std::string list, method = "cupec", out, shard = "0/1";
  bool map = false, resume = false;
  bool from_3dtk_frame = false;  // --3dtk-frame: PCDs in 3DTK's frame and centimetres
  std::optional<int> jobs;  // unset = one per CPU thread
  SegmentOptions options;
  DualMapOptions map_options;
  Exec exec;
};

void run_batch_command(const BatchArgs& a, const CLI::App& sub) {
  // Everything is validated before any scan is touched.
  const SegmentMethod& method = a.map ? find_map_method(a.method) : find_segment_method(a.method);
  check_segment_options(method, a.options);
  if (!a.map)
    for (const char* o : {"--resolution", "--depth", "--free-space", "--max-range"})
      if (sub.count(o) > 0) throw Error(o, "only applies with --map");
  if (a.map) make_key_params(a.map_options.grid);  // Error("octree", ...) for a bad grid
  const batch::Shard shard = batch::parse_shard(a.shard);
  if (a.jobs && *a.jobs < 1)
    throw Error("-j", "needs at least 1 scan in flight (got " + std::to_string(*a.jobs) + ")");
  std::vector<std::string> paths = a.inputs;
  if (!a.list.empty()) {
    const std::vector<std::string> listed = batch::read_list_file(a.list);
    paths.insert(paths.end(), listed.begin(), listed.end());
  }
  const std::vector<batch::BatchInput> all = batch::prepare_inputs(paths);
  if (a.from_3dtk_frame)  // on the whole list, before any work, so every shard agrees
    for (const batch::BatchInput& in : all)
      if (lower_ext(in.path) == ".3d")
        throw Error(in.path, "--3dtk-frame applies to PCD inputs; a .3d file is converted from "
                             "3DTK's frame already");
  const std::vector<batch::BatchInput> mine = batch::select_shard(all, shard);

  // Reuse freed scan buffers instead of fresh pages per scan (page faults serialize the
  // scans in flight; docs/batch.md "Memory allocation").
  batch::keep_freed_memory_for_reuse();
  batch::InterruptHandler interrupt;  // SIGINT / SIGTERM: stop cleanly (docs/batch.md)
  batch::BatchConfig config;
  config.out_dir = a.out;
  config.exec = a.exec;
  config.jobs = a.jobs ? *a.jobs : thread_count(Exec{Backend::Tbb, a.exec.threads});
  // With several scans in flight, scan-level parallelism with serial kernels is the default:
  // measured faster than the kernels' TBB loops in the shared arena (tools/bench_batch.sh,
  // docs/batch.md). An explicit --backend is kept.
  if (sub.count("--backend") == 0 && config.jobs > 1) config.exec.backend = Backend::Serial;
  config.resume = a.resume;
  config.from_3dtk_frame = a.from_3dtk_frame;
  config.shard = shard;
  config.options = a.options;
  config.map = a.map;
  config.map_options = a.map_options;
  config.stop = &interrupt.flag();
  config.progress = stdout;
  config.progress_tty = ::isatty(::fileno(stdout)) != 0;

  std::printf("batch: %zu scans%s, %s, method %s, -j %d, back-end %s, %d threads -> %s\n",
              mine.size(),
              shard.count > 1 ? (" (shard " + a.shard + " of " + std::to_string(all.size()) +
                                 " inputs)").c_str()
                              : "",
              a.map ? "dual maps" : "segments", method.name.c_str(), config.jobs,
              backend_name(config.exec.backend), thread_count(Exec{Backend::Tbb, a.exec.threads}),
              a.out.c_str());
  std::fflush(stdout);
  config.stop_reason = [&interrupt] { return batch::signal_name(interrupt.signal_number()); };
  const std::vector<batch::ScanRecord> records = batch::run_batch(mine, method, config);

  const batch::BatchTotals t = batch::count_records(records, 0.0);
  std::printf("batch: done: %zu ok, %zu failed, %zu skipped", t.ok, t.failed, t.skipped);
  if (t.interrupted) std::printf(", %zu interrupted", t.interrupted);
  std::printf(" (of %zu); report %s\n", records.size(), batch::report_path(config).c_str());
  for (const auto& r : records)
    if (r.status == batch::ScanStatus::failed) std::printf("  failed: %s\n", r.error.c_str());
  std::fflush(stdout);
  if (t.interrupted > 0)
    throw Error("batch", std::string("interrupted by ") +
                             batch::signal_name(interrupt.signal_number()) + ": " +
                             std::to_string(t.ok) + " of " + std::to_string(records.size()) +
                             " scans written, the rest not (rerun with --resume to finish)");
  if (t.failed > 0)
    throw Error("batch", std::to_string(t.failed) + " of " + std::to_string(records.size()) +
                             " scans failed (see " + batch::report_path(config) + ")");
}

}  // namespace

void add_batch_command(CLI::App& app) {
  CLI::App* sub = app.add_subcommand(
      "batch",
      "Segment many scans (PCD, 3DTK) with scan-level parallelism; each scan's outputs go to\n"
      "DIR/<input file name without extension>/ (the files `dualmap segment` writes, or with\n"
      "--map those `dualmap map` writes), plus DIR/batch.json (see docs/batch.md)");
  auto a = std::make_shared<BatchArgs>();
  sub->add_option("inputs", a->inputs, "Scan files: .pcd or 3DTK .3d (with its .pose)");
  sub->add_flag("--3dtk-frame", a->from_3dtk_frame,
                "The PCD inputs are in 3DTK's frame and centimetres (x right, y up, z forward): "
                "convert them to metres, z up (README 'Frames and units')");
  sub->add_option("--list", a->list, "File listing input scans, one path per line ('#' = comment)");
  sub->add_option("--method", a->method,
                  "Segmentation method (with --map also 'truth': the scan's own labels):" +
                      method_list())
      ->capture_default_str();
  add_segment_method_options(sub, a->options);
  sub->add_flag("--map", a->map, "Write each scan's dual map (the files `dualmap map` writes)");
  add_map_grid_options(sub, a->map_options);
  sub->add_option("--out", a->out, "Output folder DIR (created if missing)")->required();
  sub->add_option("-j,--jobs", a->jobs, "Scans in flight at once (default: one per thread)");
  sub->add_flag("--resume", a->resume, "Skip scans whose DIR/<stem>/ outputs are complete");
  sub->add_option("--shard", a->shard,
                  "I/N: process only every N-th input (sorted order) starting at 0-based I")
      ->capture_default_str();
  add_exec_options(sub, a->exec);
  sub->get_option("--backend")
      ->description("Kernel back-end: serial, tbb, openmp or vulkan (default: tbb with -j 1, "
                    "serial with -j > 1: scan-level parallelism, see docs/batch.md)")
      ->default_str("");
  sub->callback([a, sub] { run_batch_command(*a, *sub); });
}

}  // namespace dualmap::cli
