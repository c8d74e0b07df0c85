#pragma once
// Synthetic-scan stress runs (`build/stress`, test_stress): many random simulated scans, the
// whole pipeline (mesh, normals, Cupec and Przybylski segmentation, dual-map insertion) on
// every back-end, and the invariants every result must satisfy (docs/hardening.md).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "host/sim/scanner.hpp"
#include "kernels/backend.hpp"

namespace dualmap::stress {

/// One stress case, fully determined by its seed (case_for_seed).
struct StressCase {
  uint64_t seed = 0;
  int objects = 0;                ///< boxes and slabs of the `random` scene
  sim::ScannerConfig scanner;     ///< noise, tilt range, mixed pixels, max range, ...
  double sigma_p = 0.015;         ///< metres, given to both methods (>= 3 * noise sigma)
  enum class Kind { Normal, NearEmpty, Empty } kind = Kind::Normal;
  std::string describe() const;   ///< one line: seed, kind, noise, tilt range, ...
};

/// The case of `seed`: about 1 in 20 is empty (max range below every surface), 1 in 20
/// near-empty (a handful of returns), the rest a random scene with noise 0..12 mm, a random
/// tilt window, mixed-pixel probability 0..1 and 1 or 2 degree steps (small scans: seconds
/// per case on 2 cores).
StressCase case_for_seed(uint64_t seed);

/// The measured figures and problems of one case.
struct CaseResult {
  StressCase c;
  size_t valid_points = 0;
  int gt_planes = 0;               ///< ground-truth planes with >= min_size points
  int correct[2] = {0, 0};         ///< SegComp correct detections: cupec, przybylski
  double worst_rms_ratio = 0.0;    ///< max over segments of RMS(after refit) / sigma_p
  double vulkan_normal_diff = 0.0; ///< max |component difference| of Vulkan vs reference normals
  double seconds = 0.0;
  bool graceful_error = false;     ///< an (empty) input was rejected with dualmap::Error
  std::vector<std::string> failures;  ///< invariant violations, empty when the case passed
  /// Correct share of GT planes, or -1 when there are none: method 0 cupec, 1 przybylski.
  double correct_share(int method) const {
    return gt_planes > 0 ? static_cast<double>(correct[method]) / gt_planes : -1.0;
  }
};

/// Per-case floor of the SegComp correct share (build/stress --floor). Off by default: single
/// cases reach 0 (seed 30: 0 of 3 planes for both methods), so the floor that holds is on the
/// run's mean (kMeanCorrectFloor).
constexpr double kCorrectFloor = 0.0;
/// Floor of the mean SegComp correct share per method over a run's scored cases, measured: 0.736
/// (Cupec) and 0.738 (Przybylski) on seeds 1-100, 0.730 / 0.708 on seeds 1-20 (docs/hardening.md).
constexpr double kMeanCorrectFloor = 0.65;

struct StressOptions {
  uint64_t seed_base = 1;
  int scans = 1000;
  std::vector<Backend> backends;   ///< empty: serial, tbb, openmp and vulkan when available
  int threads = 2;                 ///< threads of the parallel back-ends
  /// Per-case floor of the SegComp correct-detection share (T = 0.8, min_size 100) on
  /// Normal cases with at least 3 such GT planes (measured, docs/hardening.md).
  double correct_floor = kCorrectFloor;
  double mean_correct_floor = kMeanCorrectFloor;  ///< floor of the run's mean correct share
};

/// The back-ends a run uses: options.backends, or every one available here.
std::vector<Backend> stress_backends(const StressOptions& options);

/// Runs one case on `backends` and checks every invariant (the first back-end is the
/// reference the others must match exactly).
CaseResult run_case(const StressCase& c, const std::vector<Backend>& backends, int threads,
                    double correct_floor);

/// Runs options.scans cases from seed_base, calling `progress` after each.
std::vector<CaseResult> run_stress(const StressOptions& options,
                                   const std::function<void(const CaseResult&)>& progress = {});

/// Problems of the run as a whole: a method whose mean correct share over the scored cases (normal,
/// >= 3 GT planes) is below options.mean_correct_floor. Empty when the run passed.
std::vector<std::string> run_failures(const std::vector<CaseResult>& results, const StressOptions& options);

/// Human-readable summary: counts, failures, the worst cases (lowest correct share, highest
/// RMS ratio, slowest) with a replay command each.
std::string stress_report(const std::vector<CaseResult>& results, const StressOptions& options);

}  // namespace dualmap::stress
