#include "host/bench/run_bench.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "host/core/atomic_file.hpp"
#include "host/core/error.hpp"
#include "host/plot/bar_chart.hpp"
#include "host/vk/available.hpp"

namespace dualmap::bench {

namespace {

using Clock = std::chrono::steady_clock;

std::string read_loadavg() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  if (!(in >> a >> b >> c)) return "";
  return a + " " + b + " " + c;
}

// The test hook: changes one value so that the comparison must report it.
void perturb(StageOutput& out) {
  for (auto& v : out.ints)
    if (!v.empty()) {
      v[0] += 1;
      return;
    }
  for (auto& v : out.floats)
    if (!v.empty()) {
      v[0] = std::isnan(v[0]) ? 1.0f : v[0] + 1.0f;
      return;
    }
}

}  // namespace

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::vector<Backend> available_backends() {
  std::vector<Backend> b = {Backend::Serial, Backend::Tbb, Backend::OpenMP};
  if (vulkan_available()) b.push_back(Backend::Vulkan);
  return b;
}

BenchReport run_bench(const BenchConfig& config) {
  if (config.repetitions < 1)
    throw Error("--repetitions", "must be at least 1 (got " + std::to_string(config.repetitions) + ")");
  if (config.sizes.empty()) throw Error("--sizes", "no size to run");
  std::vector<Backend> backends = config.backends.empty() ? available_backends() : config.backends;
  if (std::find(backends.begin(), backends.end(), Backend::Vulkan) != backends.end() &&
      !vulkan_available())
    throw Error("--backend", vulkan_unavailable_reason());
  // Serial first: it is the reference of every comparison and ratio.
  backends.erase(std::remove(backends.begin(), backends.end(), Backend::Serial), backends.end());
  backends.insert(backends.begin(), Backend::Serial);

  BenchReport report;
  report.vulkan_device = vulkan_status();
  report.threads = thread_count(Exec{Backend::Tbb, config.threads});
  report.repetitions = config.repetitions;
  report.load = read_loadavg();
  for (Backend b : backends) report.backends.push_back(backend_name(b));

  for (const ScanSize& size : config.sizes) {
    const BenchInput input = make_bench_input(size);
    for (const StageDef& stage : bench_stages()) {
      if (config.kernels_only && !stage.kernel) continue;
      if (config.progress) {
        std::fprintf(config.progress, "bench: %s %s\n", size.name().c_str(), stage.name.c_str());
        std::fflush(config.progress);
      }
      // Untimed first run of each back-end (warm-up, output for the check), then the timed
      // repetitions interleaved over the back-ends, so load changes hit all of them alike.
      std::vector<BenchRow> rows(backends.size());
      std::vector<std::vector<double>> times(backends.size());
      StageOutput reference;
      for (size_t k = 0; k < backends.size(); ++k) {
        BenchRow& r = rows[k];
        r.size = size.name();
        r.stage = stage.name;
        r.backend = backend_name(backends[k]);
        r.kernel = stage.kernel;
        r.points = size.points();
        if (backends[k] == Backend::Vulkan && !stage.on_vulkan) {
          r.note = "no Vulkan kernel";
          continue;
        }
        r.ran = true;
        const Exec exec{backends[k], backends[k] == Backend::Serial ? 1 : config.threads};
        try {
          StageOutput out = stage.run(exec, input);
          if (config.perturb && *config.perturb == backends[k]) perturb(out);
          if (k == 0) {
            reference = std::move(out);
            r.note = "reference";
          } else {
            const float tol = float_tolerance(backends[k]);
            r.mismatch = stage.compare ? stage.compare(input, reference, out, tol, r.note)
                                       : compare_outputs(reference, out, tol);
          }
        } catch (const std::exception& e) {
          r.mismatch = std::string("failed: ") + e.what();
          r.ran = false;
        }
      }
      for (int rep = 0; rep < config.repetitions; ++rep)
        for (size_t k = 0; k < backends.size(); ++k) {
          if (!rows[k].ran) continue;
          const Exec exec{backends[k], backends[k] == Backend::Serial ? 1 : config.threads};
          const auto t0 = Clock::now();
          stage.run(exec, input);
          times[k].push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
        }
      for (size_t k = 0; k < backends.size(); ++k) {
        BenchRow& r = rows[k];
        if (r.ran) {
          r.median_ms = median(times[k]);
          r.min_ms = *std::min_element(times[k].begin(), times[k].end());
          r.mpts_per_s = r.median_ms > 0 ? r.points / (r.median_ms * 1e3) : 0.0;
          r.vs_serial = r.median_ms > 0 && rows[0].ran ? rows[0].median_ms / r.median_ms : 0.0;
        }
        if (!r.mismatch.empty()) ++report.mismatches;
        report.rows.push_back(std::move(r));
      }
    }
  }
  return report;
}

std::string format_table(const BenchReport& rep) {
  std::ostringstream os;
  char line[512];
  std::snprintf(line, sizeof line, "%-10s %-19s %-7s %11s %9s %10s  %s\n", "size", "stage",
                "backend", "median ms", "Mpts/s", "vs serial", "check");
  os << line;
  for (const BenchRow& r : rep.rows) {
    const std::string check = !r.mismatch.empty() ? "MISMATCH: " + r.mismatch
                              : !r.ran             ? "-- " + r.note
                              : r.note == "reference" ? "reference"
                              : r.note.empty()        ? "same as serial"
                                                      : "same as serial (" + r.note + ")";
    if (r.ran)
      std::snprintf(line, sizeof line, "%-10s %-19s %-7s %11.2f %9.2f %9.2fx  %s\n", r.size.c_str(),
                    r.stage.c_str(), r.backend.c_str(), r.median_ms, r.mpts_per_s, r.vs_serial,
                    check.c_str());
    else
      std::snprintf(line, sizeof line, "%-10s %-19s %-7s %11s %9s %10s  %s\n", r.size.c_str(),
                    r.stage.c_str(), r.backend.c_str(), "-", "-", "-", check.c_str());
    os << line;
  }
  return os.str();
}

void write_bench_json(const std::string& path, const BenchReport& rep) {
  nlohmann::ordered_json j;
  j["vulkan_device"] = rep.vulkan_device;
  j["threads"] = rep.threads;
  j["repetitions"] = rep.repetitions;
  j["load"] = rep.load;
  j["backends"] = rep.backends;
  j["mismatches"] = rep.mismatches;
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (const BenchRow& r : rep.rows)
    rows.push_back({{"size", r.size},
                    {"stage", r.stage},
                    {"kind", r.kernel ? "kernel" : "pipeline"},
                    {"backend", r.backend},
                    {"points", r.points},
                    {"ran", r.ran},
                    {"note", r.note},
                    {"median_ms", r.median_ms},
                    {"min_ms", r.min_ms},
                    {"mpts_per_s", r.mpts_per_s},
                    {"vs_serial", r.vs_serial},
                    {"matches_serial", r.mismatch.empty()},
                    {"mismatch", r.mismatch}});
  j["rows"] = std::move(rows);
  write_file_atomic(path, [&](std::ostream& os) { os << j.dump(2) << '\n'; }, false);
}

void write_bench_plot(const std::string& path, const BenchReport& rep) {
  plot::BarChart chart;
  chart.title = "dualmap bench: speed-up over serial (median of " +
                std::to_string(rep.repetitions) + ", " + std::to_string(rep.threads) + " threads)";
  chart.y_label = "speed-up over serial (x)";
  chart.series = rep.backends;
  chart.reference = 1.0;
  chart.value_suffix = "x";
  chart.footnote = "- : not run on that back-end (no kernel for it there); load " + rep.load;
  std::map<std::string, size_t> series_index;
  for (size_t i = 0; i < rep.backends.size(); ++i) series_index[rep.backends[i]] = i;
  std::string panel_size;
  for (const BenchRow& r : rep.rows) {
    if (chart.panels.empty() || panel_size != r.size) {
      panel_size = r.size;
      plot::BarPanel p;
      p.title = r.size + " scan (" + std::to_string(r.points) + " points)";
      p.values.assign(rep.backends.size(), {});
      chart.panels.push_back(std::move(p));
    }
    plot::BarPanel& p = chart.panels.back();
    if (p.groups.empty() || p.groups.back() != r.stage) {
      p.groups.push_back(r.stage);
      for (auto& v : p.values) v.push_back(std::nan(""));
    }
    p.values[series_index.at(r.backend)].back() = r.ran ? r.vs_serial : std::nan("");
  }
  if (chart.panels.empty()) throw Error(path, "nothing to plot: the benchmark has no rows");
  plot::render_bar_chart(chart).save_png(path);
}

}  // namespace dualmap::bench
