// Kernel "planarity" (Cupec (2), (3)) on every back-end: equal to Serial at 1 and 2 threads,
// and to a scalar double-precision reference written independently of the element functions;
// relabelling recovers shifted segment labels; hard inputs and bad input.
#include <gtest/gtest.h>

#include <map>

#include "host/core/error.hpp"
#include "kernel_scenes.hpp"
#include "kernels/planarity.hpp"

namespace dualmap {
namespace {

using scenes::box_corner_scan;
using scenes::hard_scans;

/// A scene with segments: the box-corner scan, labels made dense (wall 1, box faces 2, 3, ...),
/// least-squares planes of each label's noise-free points (facing the sensor), PCA normals.
struct Segmented {
  Scan scan;
  Mesh mesh;
  Normals normals;
  std::vector<int32_t> label;
  std::vector<Plane> planes;
};

Segmented segmented_box(double sigma) {
  Segmented s;
  s.scan = box_corner_scan(60, 80, 0.01, sigma);
  std::map<int, int> dense;
  std::vector<PlaneMoments> moments;
  s.label.assign(s.scan.size(), 0);
  for (size_t i = 0; i < s.scan.size(); ++i) {
    if (!s.scan.valid(i)) continue;
    auto [it, fresh] = dense.emplace(s.scan.label[i], int(dense.size()) + 1);
    if (fresh) moments.emplace_back();
    s.label[i] = it->second;
    moments[it->second - 1].add(Eigen::Vector3d(s.scan.xyz_true[3 * i], s.scan.xyz_true[3 * i + 1],
                                                s.scan.xyz_true[3 * i + 2]));
  }
  for (const PlaneMoments& m : moments) s.planes.push_back(fit_plane(m, -m.centroid()).plane);
  s.mesh = build_mesh(Exec{Backend::Serial, 1}, s.scan);
  s.normals = estimate_normals(Exec{Backend::Serial, 1}, s.scan, s.mesh);
  return s;
}

// ---- scalar reference (double precision, plain loops) ----
struct RefPass {
  bool dist_ok, normal_ok;
  double dist, margin;  // margin: smallest distance of a quantity to its threshold
};

RefPass ref_pass(const Scan& scan, const Normals& nm, size_t i, const Plane& pl,
                 const PlanarityParams& prm) {
  const Eigen::Vector3d p = scan.point(i).cast<double>();
  const Eigen::Vector3d n(nm.n[3 * i], nm.n[3 * i + 1], nm.n[3 * i + 2]);
  const Eigen::Vector3d nj = pl.n.cast<float>().cast<double>();
  const double d = nj.dot(p) - double(float(pl.d));
  const double dn = (n - nj).norm();
  RefPass r;
  r.dist = std::abs(d);
  r.dist_ok = r.dist <= prm.sigma_p;
  r.normal_ok = dn <= prm.sigma_n;  // NaN -> false
  r.margin = std::min(std::abs(r.dist - prm.sigma_p), std::isnan(dn) ? 1.0 : std::abs(dn - prm.sigma_n));
  return r;
}

bool ref_accepts(const RefPass& r, const PlanarityParams& prm) {
  return r.dist_ok && (r.normal_ok || !prm.use_normal);
}

constexpr double kAmbiguous = 1e-5;  // float vs double can differ this close to a threshold

TEST(Planarity, MatchesScalarReference) {
  for (double sigma : {0.0, 0.005}) {
    const Segmented s = segmented_box(sigma);
    ASSERT_GE(s.planes.size(), 3u);
    for (bool use_normal : {true, false}) {
      PlanarityParams prm;
      prm.use_normal = use_normal;
      const Exec ex{Backend::Serial, 1};
      const auto pass = own_plane_pass(ex, s.scan, s.normals, s.label, s.planes, prm);
      const auto cls = classify_planar(ex, s.scan, s.normals, s.label, s.planes, prm);
      // Shift the labels one column right: relabelling must move them back.
      std::vector<int32_t> shifted(s.label.size(), 0);
      for (size_t i = 1; i < s.label.size(); ++i)
        if (s.scan.valid(i) && i % s.scan.cols != 0) shifted[i] = s.label[i - 1];
      const auto relabel =
          label_by_adjacent_planes(ex, s.scan, s.mesh, s.normals, shifted, s.planes, prm);
      size_t ambiguous = 0, recovered = 0, labelled = 0, planar = 0;
      for (size_t i = 0; i < s.scan.size(); ++i) {
        const int r = int(i / s.scan.cols), c = int(i % s.scan.cols);
        if (!s.scan.valid(i)) {
          EXPECT_EQ(pass[i], 0);
          EXPECT_EQ(cls[i], DUALMAP_CLASS_NO_RETURN);
          EXPECT_EQ(relabel[i], 0);
          continue;
        }
        const RefPass own = ref_pass(s.scan, s.normals, i, s.planes[s.label[i] - 1], prm);
        // Reference relabelling: candidates = own + mesh-neighbour labels of `shifted`.
        int best = 0;
        double best_d = 0, second_gap = 1e9, margin = own.margin;
        std::vector<int> cands = {shifted[i]};
        for (int k = 0; k < 6; ++k)
          if (s.mesh.nbr[i] & (1u << k))
            cands.push_back(shifted[size_t(r + kNeighbourOffsets[k][0]) * s.scan.cols + c +
                                    kNeighbourOffsets[k][1]]);
        for (int cand : cands) {
          if (cand <= 0 || cand == best) continue;
          const RefPass rp = ref_pass(s.scan, s.normals, i, s.planes[cand - 1], prm);
          margin = std::min(margin, rp.margin);
          if (!ref_accepts(rp, prm)) continue;
          if (best == 0 || rp.dist < best_d) {
            if (best != 0) second_gap = std::min(second_gap, best_d - rp.dist);
            best = cand;
            best_d = rp.dist;
          } else {
            second_gap = std::min(second_gap, rp.dist - best_d);
          }
        }
        if (margin < kAmbiguous || second_gap < kAmbiguous) {
          ++ambiguous;
          continue;
        }
        EXPECT_EQ(pass[i], (own.dist_ok ? DUALMAP_PLANE_PASS_DISTANCE : 0u) |
                               (own.normal_ok ? DUALMAP_PLANE_PASS_NORMAL : 0u)) << i;
        EXPECT_EQ(cls[i], ref_accepts(own, prm) ? DUALMAP_CLASS_PLANAR : DUALMAP_CLASS_NON_PLANAR);
        EXPECT_EQ(relabel[i], best) << "vertex " << i;
        planar += cls[i] == DUALMAP_CLASS_PLANAR;
        labelled += relabel[i] != 0;
        recovered += relabel[i] == s.label[i];
      }
      std::printf("sigma %.3f use_normal %d: planar %zu, relabelled %zu, recovered %zu, "
                  "ambiguous %zu of %zu valid\n",
                  sigma, use_normal, planar, labelled, recovered, ambiguous,
                  s.scan.valid_count());
      EXPECT_LE(ambiguous, 2u);
      EXPECT_GT(double(recovered), 0.95 * double(s.scan.valid_count()));
      EXPECT_GT(double(planar), 0.95 * double(s.scan.valid_count()));
    }
  }
}

TEST(Planarity, BadInputThrows) {
  const Segmented s = segmented_box(0.0);
  const Exec ex{Backend::Serial, 1};
  std::vector<int32_t> bad = s.label;
  bad[100] = int32_t(s.planes.size()) + 1;
  EXPECT_THROW(own_plane_pass(ex, s.scan, s.normals, bad, s.planes), Error);
  bad[100] = -1;
  EXPECT_THROW(classify_planar(ex, s.scan, s.normals, bad, s.planes), Error);
  bad.pop_back();
  EXPECT_THROW(label_by_adjacent_planes(ex, s.scan, s.mesh, s.normals, bad, s.planes), Error);
  EXPECT_THROW(own_plane_pass(ex, s.scan, Normals{}, s.label, s.planes), Error);
  PlanarityParams only_distance;
  only_distance.use_normal = false;  // normals may be omitted then
  EXPECT_NO_THROW(own_plane_pass(ex, s.scan, Normals{}, s.label, s.planes, only_distance));
}

class PlanarityBackends : public ::testing::TestWithParam<Backend> {};

TEST_P(PlanarityBackends, EqualsSerialOnEveryScene) {
  DUALMAP_SKIP_UNAVAILABLE(GetParam());
  std::vector<Segmented> scenes_;
  for (auto& [name, scan] : hard_scans()) {
    Segmented s;
    s.scan = scan;
    s.mesh = build_mesh(Exec{Backend::Serial, 1}, s.scan);
    s.normals = estimate_normals(Exec{Backend::Serial, 1}, s.scan, s.mesh);
    s.label.assign(s.scan.size(), 0);
    for (size_t i = 0; i < s.scan.size(); ++i) s.label[i] = s.scan.valid(i) ? 1 + int(i % 2) : 0;
    s.planes = {Plane{Eigen::Vector3d(-1, -0.3, -0.2).normalized(), -2.8},
                Plane{Eigen::Vector3d(-1, 0, 0), -3.0}};
    scenes_.push_back(std::move(s));
  }
  scenes_.push_back(segmented_box(0.005));
  for (const Segmented& s : scenes_) {
    const Exec ref_ex{Backend::Serial, 1};
    const auto pass = own_plane_pass(ref_ex, s.scan, s.normals, s.label, s.planes);
    const auto cls = classify_planar(ref_ex, s.scan, s.normals, s.label, s.planes);
    const auto rel = label_by_adjacent_planes(ref_ex, s.scan, s.mesh, s.normals, s.label, s.planes);
    for (int threads : {1, 2}) {
      const Exec ex{GetParam(), threads};
      EXPECT_EQ(own_plane_pass(ex, s.scan, s.normals, s.label, s.planes), pass);
      EXPECT_EQ(classify_planar(ex, s.scan, s.normals, s.label, s.planes), cls);
      EXPECT_EQ(label_by_adjacent_planes(ex, s.scan, s.mesh, s.normals, s.label, s.planes), rel);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllBackends, PlanarityBackends, ::testing::ValuesIn(scenes::kAllBackends),
                         scenes::backend_param_name);

}  // namespace
}  // namespace dualmap
