// The short stress run (the long one is build/stress, docs/hardening.md): 20 random simulated
// scans through the whole pipeline on every available back-end, every invariant checked.
#include <gtest/gtest.h>

#include "host/stress/stress.hpp"

namespace dualmap::stress {
namespace {

TEST(Stress, TwentyRandomScansKeepEveryInvariantOnEveryBackend) {
  StressOptions o;
  o.scans = 20;
  o.seed_base = 1;
  o.correct_floor = kCorrectFloor;
  const std::vector<CaseResult> results = run_stress(o);
  ASSERT_EQ(results.size(), 20u);
  size_t failed = 0;
  for (const CaseResult& r : results) failed += !r.failures.empty();
  EXPECT_EQ(failed, 0u) << stress_report(results, o);
  EXPECT_TRUE(run_failures(results, o).empty()) << stress_report(results, o);
  // The run covers what it claims: some empty or near-empty case and some scored scene.
  size_t degenerate = 0, scored = 0;
  for (const CaseResult& r : results) {
    degenerate += r.c.kind != StressCase::Kind::Normal;
    scored += r.c.kind == StressCase::Kind::Normal && r.gt_planes >= 3;
  }
  EXPECT_GT(degenerate, 0u);
  EXPECT_GT(scored, 10u);
}

/// Failures the 1000-scan run found, replayed on every back-end: seed 425 (Przybylski kept
/// a mixed-pixel segment with RMS 17.5 mm > sigma_p 15 mm) and seed 572 (Vulkan PCA normals:
/// the orientation of a normal nearly perpendicular to its view ray).
TEST(Stress, CasesTheLongRunFoundStayFixed) {
  for (const uint64_t seed : {425u, 572u}) {
    const CaseResult r = run_case(case_for_seed(seed), stress_backends({}), 2, kCorrectFloor);
    EXPECT_TRUE(r.failures.empty()) << "seed " << seed << ": " << r.failures.front();
  }
}

TEST(Stress, CasesAreReproducibleFromTheirSeed) {
  const StressCase a = case_for_seed(77), b = case_for_seed(77), c = case_for_seed(78);
  EXPECT_EQ(a.describe(), b.describe());
  EXPECT_NE(a.describe(), c.describe());
}

TEST(Stress, AnInvariantViolationIsReported) {
  // A floor no segmentation can reach must fail a normal case with planes: the check can fail.
  for (uint64_t seed = 1; seed < 40; ++seed) {
    const StressCase c = case_for_seed(seed);
    if (c.kind != StressCase::Kind::Normal) continue;
    const CaseResult r = run_case(c, {Backend::Serial}, 1, 1.01);
    if (r.gt_planes < 3) continue;
    ASSERT_FALSE(r.failures.empty());
    EXPECT_NE(r.failures[0].find("below the floor"), std::string::npos) << r.failures[0];
    return;
  }
  FAIL() << "no normal case with 3 GT planes in seeds 1..39";
}

}  // namespace
}  // namespace dualmap::stress
