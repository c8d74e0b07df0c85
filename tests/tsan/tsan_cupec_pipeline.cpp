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

#include "host/seg/cupec/expand_segment.hpp"
#include "host/seg/cupec/grow_pipeline.hpp"
#include "host/seg/cupec/noise.hpp"
#include "host/seg/cupec/region_growing.hpp"
#include "host/seg/cupec/seed_order.hpp"
#include "host/seg/cupec/state.hpp"
#include "kernel_scenes.hpp"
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

Input make_input() {
  Input in;
  in.scan = scenes::box_corner_scan(90, 180, 0.006, 0.06);
  std::mt19937 rng(3);  // holes: 3 % of the points without a return
  std::bernoulli_distribution hole(0.03);
  for (size_t i = 0; i < in.scan.size(); ++i)
    if (hole(rng))
      for (int k = 0; k < 3; ++k) in.scan.xyz[3 * i + k] = std::nanf("");
  const Exec e{Backend::Serial, 1};
  in.mesh = build_mesh(e, in.scan);
  in.normals = estimate_normals(e, in.scan, in.mesh);
  in.params.sigma_p = std::clamp(
      in.params.noise_factor * estimate_noise(e, in.scan, in.mesh, in.normals),
      in.params.sigma_p_min, std::max(in.params.sigma_p_min, in.params.sigma_p_max));
  return in;
}

void prepare(State& s, const Input& in) {
  cupec::init_state(s, Exec{Backend::Serial, 1}, in.scan, in.mesh, in.normals, in.params);
  cupec::seed_order(s.usable.data(), s.n, in.params.seed, s.order, s.draws);
}

TEST(TsanCupecPipeline, TwoThreadsGiveThePlainLoopsSegmentsWithoutARace) {
  const Input in = make_input();
  State want;
  prepare(want, in);
  for (int32_t seed : want.order) {  // Alg. 1 lines 4-12, the plain loop
    if (want.seg[seed] != 0) continue;
    const int32_t id = static_cast<int32_t>(want.planes.size());
    want.planes.emplace_back();
    want.size.push_back(0);
    std::vector<int32_t> frontier;
    cupec::grow_segment(want, seed, id, frontier);
    if (want.params.expand && want.size[id] >= want.params.expand_min_size)
      cupec::expand_segment(want, id, frontier);
  }
  ASSERT_GT(want.planes.size(), 20u);  // many hand-overs
  State got;
  int overlapped = 0;  // runs in which the second thread grew segments (kTwoThreads: it joins
                       // whenever it starts; the pair must really run side by side)
  for (int rep = 0; rep < 8; ++rep) {
    prepare(got, in);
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
