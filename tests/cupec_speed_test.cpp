// The speed work on Cupec's segmentation must not change its results. Each fast path here is
// checked against the straightforward code it replaced: estimate_noise (sorting network and
// radix selection vs insertion sort and nth_element), State::fit (six spelled-out moments vs
// PlaneMoments::add), and the State kept per thread between calls (a reused State gives the
// labels of a fresh one, across scans of different sizes).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <thread>

#include "builtin_scan.hpp"
#include "host/seg/cupec/cupec.hpp"
#include "host/seg/cupec/noise.hpp"
#include "host/seg/cupec/state.hpp"
#include "kernel_scenes.hpp"
#include "kernels/mesh.hpp"
#include "kernels/normals.hpp"

namespace dualmap {
namespace {

struct Input {
  Scan scan;
  Mesh mesh;
  Normals normals;
};

Input make_input(Scan scan) {
  const Exec e{Backend::Serial, 1};
  Input in;
  in.mesh = build_mesh(e, scan);
  in.normals = estimate_normals(e, scan, in.mesh);
  in.scan = std::move(scan);
  return in;
}

Scan sim_scan(const char* scene) { return testutil::simulate_builtin(scene); }

/// estimate_noise as first written: per vertex the residuals in neighbour order, insertion
/// sort, median (NaN where there is none: `per_vertex`); over vertices std::nth_element.
double reference_noise(const Scan& scan, const Mesh& mesh, const Normals& normals,
                       std::vector<float>* per_vertex = nullptr) {
  const float* xyz = scan.xyz.data();
  const float* nrm = normals.n.data();
  std::vector<float> res;
  if (per_vertex) per_vertex->assign(scan.size(), NAN);
  for (int r = 0; r < scan.rows; ++r)
    for (int c = 0; c < scan.cols; ++c) {
      const size_t v = static_cast<size_t>(r) * scan.cols + c;
      const float nx = nrm[3 * v], ny = nrm[3 * v + 1], nz = nrm[3 * v + 2];
      if (!std::isfinite(nx) || !std::isfinite(ny) || !std::isfinite(nz)) continue;
      float e6[6];
      int n = 0;
      for (int k = 0; k < 6; ++k) {
        if (!(mesh.nbr[v] >> k & 1)) continue;
        const int rr = r + kNeighbourOffsets[k][0], cc = c + kNeighbourOffsets[k][1];
        if (rr < 0 || cc < 0 || rr >= scan.rows || cc >= scan.cols) continue;
        const size_t u = static_cast<size_t>(rr) * scan.cols + cc;
        const float e = nx * (xyz[3 * u] - xyz[3 * v]) + ny * (xyz[3 * u + 1] - xyz[3 * v + 1]) +
                        nz * (xyz[3 * u + 2] - xyz[3 * v + 2]);
        if (std::isfinite(e)) e6[n++] = std::abs(e);
      }
      if (n < 3) continue;
      for (int i = 1; i < n; ++i)  // insertion sort, as the first version
        for (int j = i; j > 0 && e6[j - 1] > e6[j]; --j) std::swap(e6[j - 1], e6[j]);
      const float med = (n & 1) ? e6[n / 2] : 0.5f * (e6[n / 2 - 1] + e6[n / 2]);
      if (per_vertex) (*per_vertex)[v] = med;
      if (std::isfinite(med)) res.push_back(med);
    }
  if (res.size() < 10) return 0.0;
  std::nth_element(res.begin(), res.begin() + res.size() / 2, res.end());
  return res[res.size() / 2] / 0.954;
}

TEST(CupecSpeed, NoiseEqualsTheStraightforwardComputation) {
  std::vector<Input> inputs;
  inputs.push_back(make_input(sim_scan("office")));
  inputs.push_back(make_input(scenes::box_corner_scan(60, 80, 0.01, 0.003)));
  Input thin = make_input(scenes::box_corner_scan(90, 70, 0.008, 0.002));
  std::mt19937 rng(3);
  for (uint8_t& b : thin.mesh.nbr) b = static_cast<uint8_t>(b & rng());  // 0-6 neighbours
  inputs.push_back(std::move(thin));
  for (const Input& in : inputs) {
    const double ref = reference_noise(in.scan, in.mesh, in.normals);
    EXPECT_GT(ref, 0.0);
    for (const Exec& e : {Exec{Backend::Serial, 1}, Exec{Backend::Tbb, 2}, Exec{Backend::OpenMP, 2}})
      EXPECT_EQ(estimate_noise(e, in.scan, in.mesh, in.normals), ref) << backend_name(e.backend);
  }
}

// The residual of every vertex (8-column vector rows inside the grid, the element function
// on its border) equals the reference's to the bit, with holes in the points and normals and
// random neighbour masks, on every back-end.
TEST(CupecSpeed, NoiseResidualsEqualTheReferencePerVertex) {
  std::vector<Input> inputs;
  inputs.push_back(make_input(sim_scan("office")));
  for (int cols : {3, 9, 17, 70}) {
    Input in = make_input(scenes::box_corner_scan(40, cols, 0.01, 0.003));
    std::mt19937 rng(static_cast<unsigned>(cols));
    for (uint8_t& b : in.mesh.nbr) b = static_cast<uint8_t>(b & (rng() | rng()));
    for (size_t v = 0; v < in.scan.size(); ++v) {
      if (rng() % 17 == 0) in.scan.xyz[3 * v + rng() % 3] = NAN;
      if (rng() % 19 == 0) in.normals.n[3 * v + rng() % 3] = NAN;
    }
    inputs.push_back(std::move(in));
  }
  for (const Input& in : inputs) {
    std::vector<float> ref;
    reference_noise(in.scan, in.mesh, in.normals, &ref);
    for (const Exec& e : {Exec{Backend::Serial, 1}, Exec{Backend::Tbb, 2}, Exec{Backend::OpenMP, 2}}) {
      std::vector<float> got(in.scan.size(), 1.0f);
      noise_residuals(e, in.scan, in.mesh, in.normals, got.data());
      size_t finite = 0, bad = 0;
      for (size_t v = 0; v < got.size(); ++v) {
        finite += std::isfinite(ref[v]);
        const bool same = std::isnan(ref[v]) ? std::isnan(got[v])
                                             : std::memcmp(&ref[v], &got[v], sizeof(float)) == 0;
        if (!same && bad++ < 5)
          ADD_FAILURE() << "vertex " << v << " of " << in.scan.rows << "x" << in.scan.cols
                        << ": " << got[v] << " vs " << ref[v] << " (" << backend_name(e.backend) << ")";
      }
      EXPECT_EQ(bad, 0u);
      EXPECT_GT(finite, got.size() / 3);
    }
  }
}

// With no range term every usable vertex has the same criterion (2) threshold and the tests
// read it from State::tol_uniform; a range term of 1e-12 per metre rounds to the same float
// thresholds but takes the per-vertex path: the labels must agree.
TEST(CupecSpeed, UniformThresholdGivesThePerVertexLabels) {
  const Input in = make_input(sim_scan("polyhedra"));
  const Exec e{Backend::Serial, 1};
  CupecParams p;
  p.sigma_p = 0.015;
  const std::vector<int32_t> uniform = segment_cupec(e, in.scan, in.mesh, in.normals, p).label;
  p.sigma_p_per_m = 1e-12;
  EXPECT_EQ(segment_cupec(e, in.scan, in.mesh, in.normals, p).label, uniform);
  ASSERT_GT(*std::max_element(uniform.begin(), uniform.end()), 10);
}

// The result's planes are the least-squares fits of the final point sets (ascending vertex
// order), whether segment_cupec computed them at the end or reused expand_again's fit of a
// segment no point entered or left since (with one ExpandSegment pass every plane comes
// from segment_cupec's own pass over the vertices).
TEST(CupecSpeed, PlanesAreTheFitsOfTheFinalPointSets) {
  for (int run = 0; run < 4; ++run) {
    const char* scene = run % 2 == 0 ? "office" : "polyhedra";
    const int passes = 1 + run / 2;
    const Input in = make_input(sim_scan(scene));
    const Exec e{Backend::Serial, 1};
    CupecParams params;
    params.expand_passes = passes;
    const Segmentation seg = segment_cupec(e, in.scan, in.mesh, in.normals, params);
    ASSERT_GT(seg.segment_count(), 10);
    cupec::State s;
    CupecParams p;
    p.sigma_p = 0.01;
    cupec::init_state(s, e, in.scan, in.mesh, in.normals, p);
    for (int d = 1; d <= seg.segment_count(); ++d) {
      std::vector<int32_t> points;
      for (size_t v = 0; v < seg.label.size(); ++v)
        if (seg.label[v] == d) points.push_back(static_cast<int32_t>(v));
      const PlaneFit f = s.fit(points);
      ASSERT_TRUE(f.ok) << scene << " segment " << d;
      EXPECT_EQ(seg.planes[d - 1].n, f.plane.n) << scene << " segment " << d;
      EXPECT_EQ(seg.planes[d - 1].d, f.plane.d) << scene << " segment " << d;
    }
  }
}

TEST(CupecSpeed, FitEqualsPlaneMoments) {
  const Input in = make_input(scenes::box_corner_scan(60, 80, 0.01, 0.003));
  cupec::State s;
  cupec::init_state(s, {Backend::Serial, 1}, in.scan, in.mesh, in.normals, [] {
    CupecParams p;
    p.sigma_p = 0.01;
    return p;
  }());
  std::mt19937 rng(5);
  int compared = 0;
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<int32_t> v;
    const int n = 3 + static_cast<int>(rng() % 400);
    while (static_cast<int>(v.size()) < n) {
      const int32_t i = static_cast<int32_t>(rng() % in.scan.size());
      if (s.usable[i]) v.push_back(i);
    }
    PlaneMoments m;  // the code State::fit replaced
    const Eigen::Vector3d origin = s.point(v[0]);
    for (int32_t i : v) m.add(s.point(i) - origin);
    PlaneFit ref = fit_plane(m, s.viewpoint - origin - m.centroid());
    if (ref.ok) ref.plane.d += ref.plane.n.dot(origin);
    const PlaneFit got = s.fit(v);
    ASSERT_EQ(got.ok, ref.ok);
    if (!ref.ok) continue;
    ++compared;
    EXPECT_EQ(got.plane.n, ref.plane.n);
    EXPECT_EQ(got.plane.d, ref.plane.d);
    EXPECT_EQ(got.rms, ref.rms);
  }
  EXPECT_GT(compared, 150);
}

TEST(CupecSpeed, ReusedStateGivesTheLabelsOfAFreshOne) {
  // a and c have the same grid (181 x 361): a State reused at the same size keeps its scratch
  // buffers without refilling them (init_state), so they must be back at rest after each call.
  const Input a = make_input(sim_scan("polyhedra"));
  const Input b = make_input(scenes::box_corner_scan(60, 80, 0.01, 0.003));
  const Input c = make_input(sim_scan("office"));
  ASSERT_EQ(a.scan.size(), c.scan.size());
  const Exec e{Backend::Tbb, 2};
  std::vector<int32_t> fresh_a, fresh_b, fresh_c;
  std::thread([&] {  // a new thread: a new thread_local State
    fresh_a = segment_cupec(e, a.scan, a.mesh, a.normals).label;
  }).join();
  std::thread([&] { fresh_b = segment_cupec(e, b.scan, b.mesh, b.normals).label; }).join();
  std::thread([&] { fresh_c = segment_cupec(e, c.scan, c.mesh, c.normals).label; }).join();
  ASSERT_GT(*std::max_element(fresh_a.begin(), fresh_a.end()), 10);
  ASSERT_GT(*std::max_element(fresh_c.begin(), fresh_c.end()), 10);
  for (int round = 0; round < 2; ++round) {  // this thread's State, reused across sizes
    EXPECT_EQ(segment_cupec(e, a.scan, a.mesh, a.normals).label, fresh_a);
    EXPECT_EQ(segment_cupec(e, a.scan, a.mesh, a.normals).label, fresh_a);
    EXPECT_EQ(segment_cupec(e, c.scan, c.mesh, c.normals).label, fresh_c);
    EXPECT_EQ(segment_cupec(e, b.scan, b.mesh, b.normals).label, fresh_b);
  }
}

}  // namespace
}  // namespace dualmap
