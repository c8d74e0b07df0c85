#include "host/batch/batch_report.hpp"

#include <nlohmann/json.hpp>

#include "host/core/atomic_file.hpp"

namespace dualmap::batch {

const char* status_name(ScanStatus s) {
  switch (s) {
    case ScanStatus::ok: return "ok";
    case ScanStatus::failed: return "failed";
    case ScanStatus::skipped: return "skipped";
    case ScanStatus::interrupted: return "interrupted";
  }
  return "?";
}

BatchTotals count_records(const std::vector<ScanRecord>& records, double wall_s) {
  BatchTotals t;
  t.wall_s = wall_s;
  for (const ScanRecord& r : records) {
    if (r.status == ScanStatus::ok) ++t.ok;
    else if (r.status == ScanStatus::failed) ++t.failed;
    else if (r.status == ScanStatus::interrupted) ++t.interrupted;
    else ++t.skipped;
  }
  return t;
}

void write_batch_json(const std::string& path, const ReportHeader& h,
                      const std::vector<ScanRecord>& records, double wall_s) {
  const BatchTotals t = count_records(records, wall_s);
  nlohmann::ordered_json j;
  j["method"] = h.method;
  j["mode"] = h.mode;
  j["jobs"] = h.jobs;
  j["shard"] = {{"index", h.shard_index}, {"count", h.shard_count}};
  j["interrupted"] = !h.interrupted_by.empty();
  j["interrupted_by"] = h.interrupted_by;
  const size_t processed = t.ok + t.failed;
  j["totals"] = {{"scans", records.size()}, {"ok", t.ok},          {"failed", t.failed},
                 {"skipped", t.skipped},    {"interrupted", t.interrupted}, {"wall_s", wall_s},
                 {"scans_per_s", wall_s > 0 ? processed / wall_s : 0.0}};
  nlohmann::ordered_json scans = nlohmann::ordered_json::array();
  for (const ScanRecord& r : records) {
    nlohmann::ordered_json s;
    s["input"] = r.input;
    s["output"] = r.output;
    s["status"] = status_name(r.status);
    s["error"] = r.error;
    s["segments"] = r.segments;
    s["rows"] = r.rows;
    s["cols"] = r.cols;
    nlohmann::ordered_json st = nlohmann::ordered_json::object();
    for (const auto& [name, ms] : r.stage_ms) st[name] = ms;
    s["stage_ms"] = st;
    scans.push_back(std::move(s));
  }
  j["scans"] = std::move(scans);
  write_file_atomic(path, [&](std::ostream& os) { os << j.dump(2) << '\n'; }, false);
}

}  // namespace dualmap::batch
