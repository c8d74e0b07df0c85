#pragma once
// What `dualmap batch` records per scan, and DIR/batch.json (written atomically).
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace dualmap::batch {

/// ok: outputs written; failed: bad or unreadable scan (the batch went on); skipped: --resume
/// found its outputs complete; interrupted: SIGINT/SIGTERM came before its outputs were
/// written (in flight and discarded, or never started).
enum class ScanStatus { ok, failed, skipped, interrupted };
const char* status_name(ScanStatus s);

/// The record of one scan.
struct ScanRecord {
  std::string input;          ///< input path as given
  std::string output;         ///< its output folder, DIR/<stem>
  ScanStatus status = ScanStatus::ok;
  std::string error;          ///< failure message ("" unless failed or interrupted)
  int segments = -1;          ///< segment count (-1 when unknown: failed or skipped)
  int rows = 0, cols = 0;     ///< scan grid (0 when not read)
  /// Wall time of each stage, ms, in run order (segment mode: read, mesh, normals, method,
  /// surfel graph, [refine, simplify,] write; map mode: read, segment, map, write).
  std::vector<std::pair<std::string, double>> stage_ms;
};

/// Totals over a batch.
struct BatchTotals {
  size_t ok = 0, failed = 0, skipped = 0, interrupted = 0;
  double wall_s = 0.0;  ///< whole batch, seconds
};
BatchTotals count_records(const std::vector<ScanRecord>& records, double wall_s);

/// The batch-wide fields of the report.
struct ReportHeader {
  std::string method;
  std::string mode = "segment";  ///< "segment" or "map" (--map)
  int jobs = 1;
  size_t shard_index = 0, shard_count = 1;
  std::string interrupted_by;    ///< "" or the signal's name ("SIGINT", "SIGTERM")
};

/// Writes `path` (JSON) atomically: {"method", "mode", "jobs", "shard": {"index","count"},
/// "interrupted": bool, "interrupted_by": "SIGINT" | "", "totals": {"scans","ok","failed",
/// "skipped","interrupted","wall_s","scans_per_s"}, "scans": [{"input","output","status",
/// "error","segments","rows","cols","stage_ms": {name: ms}}]}. Throws Error(path, ...).
void write_batch_json(const std::string& path, const ReportHeader& header,
                      const std::vector<ScanRecord>& records, double wall_s);

}  // namespace dualmap::batch
