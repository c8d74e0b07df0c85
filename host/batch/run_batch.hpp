#pragma once
// The `dualmap batch` engine: a TBB pipeline over many scans with at most `jobs` in flight.
#include <atomic>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "host/batch/batch_inputs.hpp"
#include "host/batch/batch_report.hpp"
#include "host/dualmap/dual_map.hpp"
#include "host/seg/methods.hpp"
#include "kernels/backend.hpp"

namespace dualmap::batch {

struct BatchConfig {
  std::string out_dir;             ///< DIR: each scan's outputs go to DIR/<stem>/
  int jobs = 1;                    ///< scans in flight (pipeline tokens), >= 1
  Exec exec;                       ///< kernel back-end; exec.threads = whole-batch threads (0 = all)
  bool resume = false;             ///< skip scans whose DIR/<stem>/ is complete
  /// --3dtk-frame: the PCD inputs are in 3DTK's frame and centimetres (read_scan's
  /// ScanReadOptions::from_3dtk_frame); a .3d input then fails as that scan's error.
  bool from_3dtk_frame = false;
  Shard shard;                     ///< recorded in the report (inputs are already the shard's)
  SegmentOptions options;          ///< passed to the method (and --simplify to stages 6-7)
  bool map = false;                ///< --map: write each scan's dual map instead (dualmap map)
  DualMapOptions map_options;      ///< octree grid etc. for --map
  /// Raised (by a signal handler, or a test) to stop: no new scan is started, scans in flight
  /// whose writing has not begun are discarded (status interrupted, temporaries removed), the
  /// report records the interruption. nullptr = never.
  const std::atomic<bool>* stop = nullptr;
  /// What the report names as the cause when `stop` was raised (called once, at the end).
  std::function<std::string()> stop_reason = [] { return std::string("stop requested"); };
  FILE* progress = stdout;         ///< progress + messages; nullptr = silent
  bool progress_tty = false;       ///< updating line instead of periodic lines
  double progress_period_s = 5.0;  ///< seconds between plain progress lines
};

/// The four files a complete segment output folder holds for a method that does not simplify
/// (segment_scan_files(false)).
const std::vector<std::string>& segment_output_files();

/// The files one scan's output folder holds under `config` with `method`: the dual map's
/// (--map), else the segment files (with planes.ply when the method simplifies).
std::vector<std::string> expected_outputs(const BatchConfig& config, const SegmentMethod& method);

/// True when `dir` holds every file of `files` (a folder only appears under its final name
/// once complete, so this is the --resume test).
bool outputs_complete(const std::string& dir, const std::vector<std::string>& files);
/// outputs_complete(dir, segment_output_files()).
bool outputs_complete(const std::string& dir);

/// Name of the report: DIR/batch.json, or DIR/batch.shard-I-of-N.json when N > 1 (so that the
/// shards of a job array writing into one DIR never overwrite each other's report).
std::string report_path(const BatchConfig& config);

/// Runs `method` on every input: read -> mesh -> normals -> method -> surfel graph [-> refine
/// -> simplify] (or, with config.map, segmentation -> one-scan dual map) -> write into
/// DIR/.<stem>.tmp/, then renamed to DIR/<stem>/ (replacing an older one). A scan that fails
/// at any stage is recorded with its error and the rest go on. Writes the report and returns
/// the records in input order (interrupted ones included). Throws Error only for batch-wide
/// problems (DIR not writable, jobs < 1, report not writable).
std::vector<ScanRecord> run_batch(const std::vector<BatchInput>& inputs,
                                  const SegmentMethod& method, const BatchConfig& config);

}  // namespace dualmap::batch
