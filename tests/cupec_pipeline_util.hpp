#pragma once
// What the tests of Cupec's Alg. 1 pipeline share (tests/cupec_pipeline_test.cpp, and
// tests/tsan/tsan_cupec_pipeline.cpp under ThreadSanitizer): a scan's mesh, normals and default
// parameters, a prepared State, and the plain loop of Alg. 1 lines 4-12 to compare against.
#include <algorithm>
#include <utility>
#include <vector>

#include "host/seg/cupec/expand_segment.hpp"
#include "host/seg/cupec/noise.hpp"
#include "host/seg/cupec/region_growing.hpp"
#include "host/seg/cupec/seed_order.hpp"
#include "host/seg/cupec/state.hpp"
#include "kernels/mesh.hpp"
#include "kernels/normals.hpp"

namespace dualmap::testutil {

struct PipelineInput {
  Scan scan;
  Mesh mesh;
  Normals normals;
  CupecParams params;
};

/// The scan with its serial mesh and PCA normals, sigma_p as segment_cupec chooses it by default.
inline PipelineInput make_pipeline_input(Scan scan) {
  const Exec e{Backend::Serial, 1};
  PipelineInput in;
  in.scan = std::move(scan);
  in.mesh = build_mesh(e, in.scan);
  in.normals = estimate_normals(e, in.scan, in.mesh);
  in.params.sigma_p = std::clamp(
      in.params.noise_factor * estimate_noise(e, in.scan, in.mesh, in.normals),
      in.params.sigma_p_min, std::max(in.params.sigma_p_min, in.params.sigma_p_max));
  return in;
}

/// s set up for Alg. 1 on `in`: init_state and the seed order, as segment_cupec does.
inline void prepare_pipeline(cupec::State& s, const PipelineInput& in) {
  cupec::init_state(s, Exec{Backend::Serial, 1}, in.scan, in.mesh, in.normals, in.params);
  cupec::seed_order(s.usable.data(), s.n, in.params.seed, s.order, s.draws);
}

/// Alg. 1 lines 4-12 as the plain loop, on s (prepared): grow a segment from the next free
/// seed, expand it, repeat.
inline void plain_loop(cupec::State& s) {
  for (int32_t seed : s.order) {
    if (s.seg[seed] != 0) continue;
    const int32_t id = static_cast<int32_t>(s.planes.size());
    s.planes.emplace_back();
    s.size.push_back(0);
    std::vector<int32_t> frontier;
    cupec::grow_segment(s, seed, id, frontier);
    if (s.params.expand && s.size[id] >= s.params.expand_min_size)
      cupec::expand_segment(s, id, frontier);
  }
}

}  // namespace dualmap::testutil
