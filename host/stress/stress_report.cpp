// The stress run's summary, with a replay command for every case it names.
#include <algorithm>
#include <cstdio>
#include <numeric>
#include <sstream>

#include "host/stress/stress.hpp"

namespace dualmap::stress {

namespace {

std::string replay(const CaseResult& r, const StressOptions& o) {
  std::string cmd = "build/stress --seed-base " + std::to_string(r.c.seed) + " --scans 1";
  if (!o.backends.empty()) {
    cmd += " --backends ";
    for (size_t i = 0; i < o.backends.size(); ++i) {
      if (i) cmd += ',';
      cmd += backend_name(o.backends[i]);
    }
  }
  return cmd;
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

/// Mean correct share of `method` over the scored cases, or -1 when there are none.
double mean_correct_share(const std::vector<CaseResult>& results, int method, size_t* scored) {
  double sum = 0;
  size_t n = 0;
  for (const CaseResult& r : results)
    if (r.c.kind == StressCase::Kind::Normal && r.gt_planes >= 3) {
      sum += r.correct_share(method);
      ++n;
    }
  if (scored) *scored = n;
  return n ? sum / static_cast<double>(n) : -1.0;
}

}  // namespace

std::vector<std::string> run_failures(const std::vector<CaseResult>& results, const StressOptions& options) {
  std::vector<std::string> out;
  const char* methods[2] = {"cupec", "przybylski"};
  for (int m = 0; m < 2; ++m) {
    size_t n = 0;
    const double mean = mean_correct_share(results, m, &n);
    if (n > 0 && mean < options.mean_correct_floor)
      out.push_back(std::string(methods[m]) + ": mean SegComp correct share " + fmt("%.3f", mean) +
                    " over " + std::to_string(n) + " cases is below the floor " +
                    fmt("%.2f", options.mean_correct_floor));
  }
  return out;
}

std::string stress_report(const std::vector<CaseResult>& results, const StressOptions& options) {
  std::ostringstream s;
  size_t failed = 0, graceful = 0, empty = 0, near = 0;
  double seconds = 0;
  for (const CaseResult& r : results) {
    failed += !r.failures.empty();
    graceful += r.graceful_error;
    empty += r.c.kind == StressCase::Kind::Empty;
    near += r.c.kind == StressCase::Kind::NearEmpty;
    seconds += r.seconds;
  }
  s << "stress: " << results.size() << " cases (" << empty << " empty, " << near
    << " near-empty), back-ends:";
  for (Backend b : stress_backends(options)) s << " " << backend_name(b);
  s << "; " << failed << " failed, " << graceful << " rejected gracefully with dualmap::Error; "
    << fmt("%.1f", seconds) << " s\n";

  // Correct-detection share per method over the cases the floor applies to.
  const char* methods[2] = {"cupec", "przybylski"};
  std::vector<const CaseResult*> scored;
  for (const CaseResult& r : results)
    if (r.c.kind == StressCase::Kind::Normal && r.gt_planes >= 3) scored.push_back(&r);
  for (int m = 0; m < 2; ++m) {
    if (scored.empty()) break;
    std::vector<const CaseResult*> by = scored;
    std::sort(by.begin(), by.end(), [m](const CaseResult* a, const CaseResult* b) {
      return a->correct_share(m) < b->correct_share(m) ||
             (a->correct_share(m) == b->correct_share(m) && a->c.seed < b->c.seed);
    });
    double mean = 0;
    for (const CaseResult* r : by) mean += r->correct_share(m);
    mean /= static_cast<double>(by.size());
    const double p05 = by[by.size() / 20]->correct_share(m);
    s << methods[m] << ": SegComp correct share (T 0.8, regions >= 100 points, " << by.size()
      << " cases with >= 3 GT planes): mean " << fmt("%.3f", mean) << ", 5th percentile "
      << fmt("%.3f", p05) << ", min " << fmt("%.3f", by.front()->correct_share(m))
      << "; floors: per case " << fmt("%.2f", options.correct_floor) << ", mean "
      << fmt("%.2f", options.mean_correct_floor) << "\n";
    for (size_t i = 0; i < std::min<size_t>(3, by.size()); ++i)
      s << "  worst " << i + 1 << ": " << by[i]->correct[m] << "/" << by[i]->gt_planes << "  "
        << by[i]->c.describe() << "\n    replay: " << replay(*by[i], options) << "\n";
  }
  if (!results.empty()) {
    const auto rms = std::max_element(results.begin(), results.end(), [](const CaseResult& a, const CaseResult& b) {
      return a.worst_rms_ratio < b.worst_rms_ratio;
    });
    s << "largest segment RMS / sigma_p: " << fmt("%.3f", rms->worst_rms_ratio) << "  "
      << rms->c.describe() << "\n  replay: " << replay(*rms, options) << "\n";
    const auto vk = std::max_element(results.begin(), results.end(), [](const CaseResult& a, const CaseResult& b) {
      return a.vulkan_normal_diff < b.vulkan_normal_diff;
    });
    s << "largest Vulkan normal difference: " << fmt("%.2e", vk->vulkan_normal_diff) << " (seed "
      << vk->c.seed << ")\n";
    const auto slow = std::max_element(results.begin(), results.end(), [](const CaseResult& a, const CaseResult& b) {
      return a.seconds < b.seconds;
    });
    s << "slowest case: " << fmt("%.2f", slow->seconds) << " s, " << slow->valid_points
      << " points  " << slow->c.describe() << "\n";
  }
  for (const std::string& f : run_failures(results, options)) s << "RUN FAILED: " << f << "\n";
  size_t shown = 0;
  for (const CaseResult& r : results) {
    if (r.failures.empty()) continue;
    if (++shown > 20) {
      s << "... " << failed - 20 << " more failed cases\n";
      break;
    }
    s << "FAILED " << r.c.describe() << "\n  replay: " << replay(r, options) << "\n";
    for (size_t i = 0; i < std::min<size_t>(5, r.failures.size()); ++i) s << "  - " << r.failures[i] << "\n";
    if (r.failures.size() > 5) s << "  - ... " << r.failures.size() - 5 << " more\n";
  }
  return s.str();
}

}  // namespace dualmap::stress
