// Alg. 1 with the growth of later segments overlapping the ExpandSegment of earlier ones
// (host/seg/cupec/grow_pipeline.hpp) against the plain loop of Alg. 1 lines 4-12 (grow a
// segment from the next free seed, expand it, repeat): labels, plane bits, sizes and the
// stage's own counters must be the same on TBB and OpenMP with 2 threads, repeated (the two
// threads interleave differently each time), and when the publishing side grows every segment
// itself (the path it takes while the growing thread has not started).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "builtin_scan.hpp"
#include "cupec_pipeline_util.hpp"
#include "host/io/scan_io.hpp"
#include "host/seg/cupec/grow_pipeline.hpp"

namespace dualmap {
namespace {

using cupec::State;

using Input = testutil::PipelineInput;
using testutil::plain_loop;

Input make_input(Scan scan) { return testutil::make_pipeline_input(std::move(scan)); }
void prepare(State& s, const Input& in) { testutil::prepare_pipeline(s, in); }

void expect_same(const State& want, const State& got, const std::string& what) {
  ASSERT_EQ(want.planes.size(), got.planes.size()) << what;
  EXPECT_EQ(want.seg, got.seg) << what;
  EXPECT_EQ(want.size, got.size) << what;
  for (size_t id = 1; id < want.planes.size(); ++id) {
    EXPECT_EQ(want.planes[id].n, got.planes[id].n) << what << ", segment " << id;
    EXPECT_EQ(want.planes[id].d, got.planes[id].d) << what << ", segment " << id;
    if (::testing::Test::HasFailure()) return;
  }
  EXPECT_EQ(want.grow_counters.pops, got.grow_counters.pops) << what;
  EXPECT_EQ(want.grow_status, got.grow_status) << what;
}

/// The pipeline on every schedule against the plain loop; returns the segment count.
size_t compare_schedules(const Input& in, int repeats) {
  State want;
  prepare(want, in);
  plain_loop(want);
  EXPECT_GT(want.planes.size(), 10u);
  State got;  // one State reused, as segment_cupec reuses its own
  for (int rep = 0; rep < repeats; ++rep)
    for (Backend b : {Backend::Tbb, Backend::OpenMP, Backend::Serial}) {
      prepare(got, in);
      cupec::grow_and_expand(got, Exec{b, 2}, nullptr, nullptr, cupec::GrowSchedule::kTwoThreads);
      expect_same(want, got, std::string(backend_name(b)) + " x 2, run " + std::to_string(rep));
    }
  prepare(got, in);
  cupec::grow_and_expand(got, Exec{Backend::Tbb, 2}, nullptr, nullptr, cupec::GrowSchedule::kPublisherOnly);
  expect_same(want, got, "publisher alone");
  prepare(got, in);
  cupec::grow_and_expand(got, Exec{Backend::Tbb, 2});  // the default schedule for this size
  expect_same(want, got, "default schedule");
  return want.planes.size() - 1;
}

TEST(CupecPipeline, SameSegmentsAsThePlainLoopOnTheSimulatedScenes) {
  for (const char* scene : {"office", "polyhedra", "random"}) {
    SCOPED_TRACE(scene);
    compare_schedules(make_input(testutil::simulate_builtin(scene)), 4);
  }
}

TEST(CupecPipeline, SameSegmentsAsThePlainLoopOnTableSceneMug) {
  const std::string path = std::string(DUALMAP_SHARED_DATA_DIR) + "/real/table_scene_mug_stereo_textured.pcd";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "data absent: " << path;
  // Thousands of segments, most of a few points: the two sides hand over often.
  EXPECT_GT(compare_schedules(make_input(read_scan(path)), 1), 1000u);
}

}  // namespace
}  // namespace dualmap
