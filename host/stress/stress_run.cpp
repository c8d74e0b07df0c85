// Running a stress case on every back-end and checking its invariants.
#include <chrono>
#include <cmath>
#include <cstring>
#include <exception>
#include <sstream>

#include "host/core/error.hpp"
#include "host/core/plane.hpp"
#include "host/dualmap/dual_map.hpp"
#include "host/eval/segcomp.hpp"
#include "host/octree/bt_writer.hpp"
#include "host/pipeline/segment_scan.hpp"
#include "host/sim/builtin_scenes.hpp"
#include "host/sim/ray_scene.hpp"
#include "host/stress/stress.hpp"
#include "host/vk/available.hpp"
#include "kernels/normals_compare.hpp"

namespace dualmap::stress {

namespace {

constexpr const char* kMethods[2] = {"cupec", "przybylski"};
constexpr size_t kSegCompMinSize = 100;  ///< regions below this take part in no SegComp count

/// Everything one back-end computed for a case, for the comparison between back-ends.
struct BackendOutput {
  Mesh mesh;
  Normals normals;
  Segmentation seg[2];
  std::string octree_bt[2];  ///< .bt bytes of the one-scan dual map of each method
  size_t map_planes[2] = {0, 0};
};

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

bool same_planes(const std::vector<Plane>& a, const std::vector<Plane>& b) {
  if (a.size() != b.size()) return false;
  for (size_t k = 0; k < a.size(); ++k)
    if (std::memcmp(a[k].n.data(), b[k].n.data(), 3 * sizeof(double)) != 0 ||
        std::memcmp(&a[k].d, &b[k].d, sizeof(double)) != 0)
      return false;
  return true;
}

BackendOutput run_backend(const StressCase& c, const Scan& scan, const Exec& exec) {
  BackendOutput out;
  SegmentOptions so;
  so.sigma_p = c.sigma_p;
  so.seed = c.seed;
  for (int m = 0; m < 2; ++m) {
    SegmentScanResult r = segment_scan(exec, scan, find_segment_method(kMethods[m]), so);
    if (m == 0) {
      out.mesh = std::move(r.mesh);
      out.normals = std::move(r.normals);
    }
    out.seg[m] = std::move(r.seg);
    DualMapOptions dm;
    dm.free_space = c.seed % 2 == 1;
    dm.max_range = c.scanner.max_range;
    DualMap map(dm);
    map.add_scan(exec, scan, out.seg[m]);
    map.finish();
    std::ostringstream bt;
    write_bt(bt, map.octree());
    out.octree_bt[m] = bt.str();
    out.map_planes[m] = map.planes().size();
  }
  return out;
}

/// The invariants of one method's segmentation; appends problems to `fail`.
void check_segmentation(const StressCase& c, const Scan& scan, const Segmentation& seg,
                        const char* method, CaseResult& res) {
  auto fail = [&](const std::string& what) { res.failures.push_back(std::string(method) + ": " + what); };
  const int k = seg.segment_count();
  if (seg.label.size() != scan.size()) return fail("label count != scan size");
  std::vector<PlaneMoments> moments(static_cast<size_t>(k));
  for (size_t i = 0; i < scan.size(); ++i) {
    const int32_t l = seg.label[i];  // one label per point: a point is in at most one segment
    if (l < 0 || l > k) return fail("label " + std::to_string(l) + " outside 0.." + std::to_string(k));
    if (l == 0) continue;
    if (!scan.valid(i)) return fail("a no-return point is in segment " + std::to_string(l));
    moments[static_cast<size_t>(l - 1)].add(scan.point(i).cast<double>());
  }
  for (int s = 0; s < k; ++s) {
    const PlaneMoments& m = moments[static_cast<size_t>(s)];
    if (m.count == 0) return fail("segment " + std::to_string(s + 1) + " is empty (labels not dense)");
    const Plane& p = seg.planes[static_cast<size_t>(s)];
    if (!p.n.allFinite() || !std::isfinite(p.d) || std::abs(p.n.norm() - 1.0) > 1e-6)
      fail("segment " + std::to_string(s + 1) + " has a non-unit or non-finite plane");
    const PlaneFit fit = fit_plane(m);
    if (!fit.ok) continue;  // a collinear segment has no RMS to check
    const double ratio = fit.rms / c.sigma_p;
    res.worst_rms_ratio = std::max(res.worst_rms_ratio, ratio);
    if (!(ratio <= 1.0))
      fail("segment " + std::to_string(s + 1) + " (" + std::to_string(m.count) + " points) RMS " +
           std::to_string(fit.rms * 1e3) + " mm > sigma_p " + std::to_string(c.sigma_p * 1e3) + " mm");
  }
}

/// Vulkan's PCA normals differ from the CPU's by GLSL sqrt/acos/cos rounding, amplified where
/// eigenvalues are nearly equal: kernels/normals_compare.hpp states kGpuNormalTol = 5e-4 for the
/// bench scans (1.64e-4 measured); the stress scenes reach 1.3e-4 (seed 15), and the bound here
/// is 1e-3, the largest difference reported. Normals nearly perpendicular to their view ray may
/// flip orientation (compare_normals' grazing rule; the 1000-scan run's seed 572). The NaN
/// pattern must be the same; CPU back-ends must be bit-identical; labels, planes and maps must be
/// identical on every back-end.
constexpr float kVulkanNormalTol = 1e-3f;

/// Empty when the normals match, else what differs (tol 0: bit-identical).
std::string normals_mismatch(const Scan& scan, const Normals& ref, const Normals& got, float tol,
                             double& max_diff) {
  if (tol == 0.0f) return same_bits(ref.n, got.n) ? "" : "normals (not bit-identical)";
  const NormalsAgreement a = compare_normals(scan, ref, got, tol);
  max_diff = std::max(max_diff, static_cast<double>(a.max_diff));
  return a.mismatch.empty() ? "" : "normals (" + a.mismatch + ")";
}

void compare(const Scan& scan, const BackendOutput& ref, const BackendOutput& o, Backend backend,
             CaseResult& res) {
  const char* name = backend_name(backend);
  auto differ = [&](const std::string& what) {
    res.failures.push_back(std::string(name) + " differs from the reference back-end: " + what);
  };
  if (!same_bits(ref.mesh.tri, o.mesh.tri) || !same_bits(ref.mesh.nbr, o.mesh.nbr)) differ("mesh");
  const float tol = backend == Backend::Vulkan ? kVulkanNormalTol : 0.0f;
  if (const std::string d = normals_mismatch(scan, ref.normals, o.normals, tol, res.vulkan_normal_diff); !d.empty()) differ(d);
  for (int m = 0; m < 2; ++m) {
    if (ref.seg[m].label != o.seg[m].label) differ(std::string(kMethods[m]) + " labels");
    else if (!same_planes(ref.seg[m].planes, o.seg[m].planes)) differ(std::string(kMethods[m]) + " planes");
    if (ref.octree_bt[m] != o.octree_bt[m] || ref.map_planes[m] != o.map_planes[m])
      differ(std::string(kMethods[m]) + " dual map");
  }
}

}  // namespace

std::vector<Backend> stress_backends(const StressOptions& options) {
  if (!options.backends.empty()) return options.backends;
  std::vector<Backend> b{Backend::Serial, Backend::Tbb, Backend::OpenMP};
  if (vulkan_available()) b.push_back(Backend::Vulkan);
  return b;
}

CaseResult run_case(const StressCase& c, const std::vector<Backend>& backends, int threads,
                    double correct_floor) {
  const auto t0 = std::chrono::steady_clock::now();
  CaseResult res;
  res.c = c;
  try {
    const sim::SceneDesc desc = sim::builtin_scene("random", c.seed, c.objects);
    const sim::RayScene rs(sim::triangulate_scene(desc));
    Scan scan = sim::simulate_scan(rs, c.scanner, sim::sensor_pose(desc.sensor.position, desc.sensor.yaw_deg),
                                   Exec{Backend::Serial, 1});
    scan.source = "stress:" + std::to_string(c.seed);
    res.valid_points = scan.valid_count();
    if (c.kind == StressCase::Kind::Empty && res.valid_points != 0)
      res.failures.push_back("an empty case has " + std::to_string(res.valid_points) + " returns");

    std::vector<BackendOutput> outs;
    int errors = 0;
    std::string first_error;
    for (Backend b : backends) {
      try {
        outs.push_back(run_backend(c, scan, Exec{b, threads}));
      } catch (const Error& e) {
        ++errors;
        if (first_error.empty()) first_error = e.what();
      }
    }
    if (errors > 0) {
      if (c.kind == StressCase::Kind::Normal)
        res.failures.push_back("dualmap::Error on a normal scan: " + first_error);
      else if (errors != static_cast<int>(backends.size()))
        res.failures.push_back("only some back-ends reject the scan: " + first_error);
      else
        res.graceful_error = true;
    }
    if (!outs.empty()) {
      for (int m = 0; m < 2; ++m) check_segmentation(c, scan, outs[0].seg[m], kMethods[m], res);
      for (size_t b = 1; b < outs.size(); ++b) compare(scan, outs[0], outs[b], backends[b], res);
      SegCompParams sp;
      sp.min_size = kSegCompMinSize;
      for (int m = 0; m < 2; ++m) {
        const SegCompResult sc = segcomp(scan.rows, scan.cols, scan.label, outs[0].seg[m].label, scan.xyz, sp);
        res.gt_planes = static_cast<int>(sc.gt.size());
        res.correct[m] = sc.correct;
      }
      if (c.kind == StressCase::Kind::Normal && res.gt_planes >= 3)
        for (int m = 0; m < 2; ++m)
          if (res.correct_share(m) < correct_floor)
            res.failures.push_back(std::string(kMethods[m]) + ": SegComp correct " +
                                   std::to_string(res.correct[m]) + " of " +
                                   std::to_string(res.gt_planes) + " GT planes, below the floor");
    }
  } catch (const std::exception& e) {  // anything escaping here is a finding
    res.failures.push_back(std::string("exception: ") + e.what());
  }
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

std::vector<CaseResult> run_stress(const StressOptions& options,
                                   const std::function<void(const CaseResult&)>& progress) {
  const std::vector<Backend> backends = stress_backends(options);
  std::vector<CaseResult> results;
  for (int i = 0; i < options.scans; ++i) {
    results.push_back(run_case(case_for_seed(options.seed_base + static_cast<uint64_t>(i)), backends,
                               options.threads, options.correct_floor));
    if (progress) progress(results.back());
  }
  return results;
}

}  // namespace dualmap::stress
