// ThreadSanitizer run of Cupec's Alg. 1 pipeline (host/seg/cupec/grow_pipeline.hpp: the growth
// of later segments on a second thread while the calling one labels and expands, handing over
// through a log of records, spin locks and acquire / release counters): on OpenMP with 2
// threads, repeated, against the plain loop of Alg. 1 lines 4-12. TSan reports any access the
// two threads make to the same memory without an order between them; the comparison checks the
// result (tests/cupec_pipeline_test.cpp does the same on TBB, OpenMP and the real scans in the
// normal build). A noisy box scan with holes, so that there are many small segments and the
// two sides hand over often.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "cupec_pipeline_util.hpp"
#include "host/seg/cupec/grow_pipeline.hpp"
#include "kernel_scenes.hpp"

namespace dualmap {
namespace {

using cupec::State;

testutil::PipelineInput make_input() {
  Scan scan = scenes::box_corner_scan(90, 180, 0.006, 0.06);
  std::mt19937 rng(3);  // holes: 3 % of the points without a return
  std::bernoulli_distribution hole(0.03);
  for (size_t i = 0; i < scan.size(); ++i)
    if (hole(rng))
      for (int k = 0; k < 3; ++k) scan.xyz[3 * i + k] = std::nanf("");
  return testutil::make_pipeline_input(std::move(scan));
}

TEST(TsanCupecPipeline, TwoThreadsGiveThePlainLoopsSegmentsWithoutARace) {
  const testutil::PipelineInput in = make_input();
  State want;
  testutil::prepare_pipeline(want, in);
  testutil::plain_loop(want);
  ASSERT_GT(want.planes.size(), 20u);  // many hand-overs
  State got;
  int overlapped = 0;  // runs in which the second thread grew segments (kTwoThreads: it joins
                       // whenever it starts; the pair must really run side by side)
  for (int rep = 0; rep < 8; ++rep) {
    testutil::prepare_pipeline(got, in);
    const cupec::GrowExpandTimes t = cupec::grow_and_expand(
        got, Exec{Backend::OpenMP, 2}, nullptr, nullptr, cupec::GrowSchedule::kTwoThreads);
    overlapped += t.grow_work_ms > 0;
    ASSERT_EQ(want.planes.size(), got.planes.size()) << "run " << rep;
    EXPECT_EQ(want.seg, got.seg) << "run " << rep;
    EXPECT_EQ(want.size, got.size) << "run " << rep;
  }
  EXPECT_GT(overlapped, 0);
  std::printf("%zu segments; the second thread grew in %d of 8 runs\n", want.planes.size() - 1,
              overlapped);
}

}  // namespace
}  // namespace dualmap
