// build/stress: the synthetic-scan stress run (docs/hardening.md).
//   build/stress [--scans N] [--seed-base S] [--backends serial,tbb,openmp,vulkan] [--threads T]
//                [--floor F] [--quiet]
// Exit code 0 when every case passed its invariants, 1 otherwise (or on a bad option).
#include <CLI/CLI.hpp>
#include <iostream>
#include <sstream>

#include "host/core/error.hpp"
#include "host/stress/stress.hpp"

int main(int argc, char** argv) {
  using namespace dualmap;
  CLI::App app{"Synthetic-scan stress run: random simulated scans through the whole pipeline on "
               "every back-end, checking its invariants"};
  stress::StressOptions o;
  std::string backends;
  bool quiet = false;
  app.add_option("--scans", o.scans, "Number of cases (seeds seed-base, seed-base+1, ...)")->default_val(1000);
  app.add_option("--seed-base", o.seed_base, "Seed of the first case")->default_val(1);
  app.add_option("--backends", backends, "Comma-separated back-ends (default: every available one)");
  app.add_option("--threads", o.threads, "Threads of the parallel back-ends")->default_val(2);
  app.add_option("--floor", o.correct_floor,
                 "Per-case floor of the SegComp correct share (cases with >= 3 GT planes)")
      ->default_val(stress::kCorrectFloor);
  app.add_option("--mean-floor", o.mean_correct_floor,
                 "Floor of the run's mean SegComp correct share, per method")
      ->default_val(stress::kMeanCorrectFloor);
  app.add_flag("--quiet", quiet, "No line per case");
  CLI11_PARSE(app, argc, argv);
  try {
    if (o.scans < 0) throw Error("--scans", "must be >= 0");
    if (o.threads < 1) throw Error("--threads", "must be >= 1");
    std::stringstream list(backends);
    for (std::string b; std::getline(list, b, ',');)
      if (!b.empty()) o.backends.push_back(parse_backend(b));
    const auto results = stress::run_stress(o, [&](const stress::CaseResult& r) {
      if (!quiet || !r.failures.empty())
        std::cout << (r.failures.empty() ? "ok     " : "FAILED ") << r.c.describe() << ": "
                  << r.valid_points << " points, correct " << r.correct[0] << "/" << r.correct[1]
                  << " of " << r.gt_planes << ", " << r.seconds << " s" << std::endl;
    });
    const std::string report = stress::stress_report(results, o);
    std::cout << report;
    for (const auto& r : results)
      if (!r.failures.empty()) return 1;
    return stress::run_failures(results, o).empty() ? 0 : 1;
  } catch (const Error& e) {
    std::cerr << "stress: " << e.what() << "\n";
    return 1;
  }
}
