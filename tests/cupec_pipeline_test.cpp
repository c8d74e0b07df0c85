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
#include "host/io/scan_io.hpp"
#include "host/seg/cupec/expand_segment.hpp"
#include "host/seg/cupec/grow_pipeline.hpp"
#include "host/seg/cupec/noise.hpp"
#include "host/seg/cupec/region_growing.hpp"
#include "host/seg/cupec/seed_order.hpp"
#include "host/seg/cupec/state.hpp"
#include "kernels/mesh.hpp"
#include "kernels/normals.hpp"

namespace dualmap {
namespace {

using cupec::State;

struct Input {
  Scan scan;
  Mesh mesh;
  Normals normals;
  CupecParams params;
};

Input make_input(Scan scan) {
  const Exec e{Backend::Serial, 1};
  Input in;
  in.scan = std::move(scan);
  in.mesh = build_mesh(e, in.scan);
  in.normals = estimate_normals(e, in.scan, in.mesh);
  // sigma_p as segment_cupec chooses it by default.
  in.params.sigma_p = std::clamp(in.params.noise_factor * estimate_noise(e, in.scan, in.mesh, in.normals),
                                 in.params.sigma_p_min, std::max(in.params.sigma_p_min, in.params.sigma_p_max));
  return in;
}

void prepare(State& s, const Input& in) {
  cupec::init_state(s, Exec{Backend::Serial, 1}, in.scan, in.mesh, in.normals, in.params);
  cupec::seed_order(s.usable.data(), s.n, in.params.seed, s.order, s.draws);
}

/// Alg. 1 lines 4-12 as the plain loop, on s (prepared).
void plain_loop(State& s) {
  for (int32_t seed : s.order) {
    if (s.seg[seed] != 0) continue;
    const int32_t id = static_cast<int32_t>(s.planes.size());
    s.planes.emplace_back();
    s.size.push_back(0);
    std::vector<int32_t> frontier;
    cupec::grow_segment(s, seed, id, frontier);
    if (s.params.expand && s.size[id] >= s.params.expand_min_size) cupec::expand_segment(s, id, frontier);
  }
}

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
      cupec::grow_and_expand(got, Exec{b, 2});
      expect_same(want, got, std::string(backend_name(b)) + " x 2, run " + std::to_string(rep));
    }
  prepare(got, in);
  cupec::grow_and_expand(got, Exec{Backend::Tbb, 2}, nullptr, nullptr, /*only_publisher=*/true);
  expect_same(want, got, "publisher alone");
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
