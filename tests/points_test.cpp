// Kernel "points" on every back-end: equal to Serial (bit for bit) at 1 and 2 threads, and to a
// double-precision reference of the sensor model built from Eigen rotations (independent of the
// element function); pass-through of xyz scans; hard and bad inputs.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "host/core/error.hpp"
#include "kernel_scenes.hpp"
#include "host/sim/builtin_scenes.hpp"
#include "host/sim/scanner.hpp"
#include "kernels/points.hpp"

namespace dualmap {
namespace {

/// A SICK LMS 200-like grid (fan 180 deg at step_deg, tilt -45..45 or yaw 0..360) with random
/// ranges in [0.2, 30] m and some no-returns.
Scan range_scan(int rows, int cols, bool rotating, float axis_offset, unsigned seed = 3) {
  Scan s;
  s.resize(rows, cols);
  s.beams.rotating = rotating;
  s.beams.axis_offset = axis_offset;
  for (int c = 0; c < cols; ++c)
    s.beams.beam_angle.push_back(float((-90.0 + 180.0 * c / std::max(1, cols - 1)) * M_PI / 180));
  for (int r = 0; r < rows; ++r)
    s.beams.tilt_angle.push_back(
        float(rotating ? 2 * M_PI * r / rows : (-45.0 + 90.0 * r / std::max(1, rows - 1)) * M_PI / 180));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.2f, 30.0f);
  s.range.resize(s.size());
  for (size_t i = 0; i < s.size(); ++i) {
    s.range[i] = u(rng);
    if (i % 17 == 0) s.range[i] = std::nanf("");
    if (i % 23 == 0) s.range[i] = 0.0f;
    if (i % 29 == 0) s.range[i] = -1.0f;
    if (i % 31 == 0) s.range[i] = INFINITY;
  }
  return s;
}

/// Double-precision sensor model: p = R(t) (o + r d(b)), R and o per docs/kernels.md.
Eigen::Vector3d reference_point(const Scan& s, int r, int c) {
  const double t = s.beams.tilt_angle[r], b = s.beams.beam_angle[c], h = s.beams.axis_offset;
  const double range = s.range[size_t(r) * s.cols + c];
  if (!s.beams.rotating) {
    // Pitch about y, positive looks up: R x = (cos t, 0, sin t), i.e. AngleAxis(-t, y).
    const Eigen::Matrix3d R = Eigen::AngleAxisd(-t, Eigen::Vector3d::UnitY()).toRotationMatrix();
    return R * (Eigen::Vector3d(0, 0, h) + range * Eigen::Vector3d(std::cos(b), std::sin(b), 0));
  }
  const Eigen::Matrix3d R = Eigen::AngleAxisd(t, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return R * (Eigen::Vector3d(h, 0, 0) + range * Eigen::Vector3d(std::cos(b), 0, std::sin(b)));
}

// Float vs double: trig tables rounded once (<= 6e-8 relative) plus two float roundings of
// r * dir + origin; measured max |diff| / (range + h) here: 1.7e-7 (printed by the test).
constexpr double kRelTol = 5e-7;

TEST(Points, MatchesDoublePrecisionSensorModel) {
  for (bool rotating : {false, true}) {
    for (float h : {0.0f, 0.08f}) {
      const Scan s = range_scan(181, 361, rotating, h);
      const std::vector<float> xyz = points_from_ranges(Exec{Backend::Serial, 1}, s);
      ASSERT_EQ(xyz.size(), 3 * s.size());
      double worst = 0;
      for (int r = 0; r < s.rows; ++r)
        for (int c = 0; c < s.cols; ++c) {
          const size_t i = size_t(r) * s.cols + c;
          const float range = s.range[i];
          if (!(range > 0) || !std::isfinite(range)) {
            EXPECT_TRUE(std::isnan(xyz[3 * i]) && std::isnan(xyz[3 * i + 1]) &&
                        std::isnan(xyz[3 * i + 2]));
            continue;
          }
          const Eigen::Vector3d ref = reference_point(s, r, c);
          for (int k = 0; k < 3; ++k)
            worst = std::max(worst, std::abs(xyz[3 * i + k] - ref[k]) / (range + h));
          if (h == 0 && !rotating && std::abs(s.beams.beam_angle[c]) < 1.5) {
            // Oracle: the range is the distance, atan2(z, x) the pitch.
            const Eigen::Vector3d p(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
            EXPECT_NEAR(p.norm(), range, 1e-5 * range);
            EXPECT_NEAR(std::atan2(p.z(), p.x()), s.beams.tilt_angle[r], 1e-5);
          }
        }
      std::printf("rotating %d h %.2f: max |xyz - reference| / (range + h) = %.3g\n", rotating, h,
                  worst);
      EXPECT_LT(worst, kRelTol);
    }
  }
}

// The simulator fills Scan::range and Scan::beams with its own (double-precision) sensor model:
// the kernel must reproduce its xyz from them, nodding and rotating, with an axis offset.
TEST(Points, ReproduceSimulatedXyz) {
  auto device = std::make_shared<sim::EmbreeDevice>();
  const sim::SceneDesc desc = sim::builtin_scene("room");
  const sim::RayScene scene(sim::triangulate_scene(desc), device);
  for (bool rotating : {false, true}) {
    sim::ScannerConfig c;
    c.rotating = rotating;
    c.axis_offset = 0.05;
    c.step_deg = 1.0;
    c.tilt_step_deg = 1.0;
    c.want_range = true;
    const Scan s = sim::simulate_scan(scene, c, sim::sensor_pose(desc.sensor.position,
                                                                 desc.sensor.yaw_deg));
    ASSERT_TRUE(has_range_geometry(s));
    ASSERT_GT(s.valid_count(), s.size() / 4);
    const std::vector<float> xyz = points_from_ranges(Exec{Backend::Tbb, 2}, s);
    double worst = 0;
    for (size_t i = 0; i < s.size(); ++i) {
      ASSERT_EQ(s.valid(i), std::isfinite(xyz[3 * i])) << i;
      if (!s.valid(i)) continue;
      for (int k = 0; k < 3; ++k)
        worst = std::max(worst, std::abs(double(xyz[3 * i + k]) - s.xyz[3 * i + k]) /
                                    (s.range[i] + c.axis_offset));
    }
    std::printf("rotating %d: max |points - simulated xyz| / (range + h) = %.3g\n", rotating,
                worst);
    EXPECT_LT(worst, kRelTol);
  }
}

TEST(Points, XyzScansPassThrough) {
  const Scan s = scenes::box_corner_scan(20, 30, 0.01);
  const std::vector<float> xyz = scan_points(Exec{Backend::Tbb, 2}, s);
  ASSERT_EQ(xyz.size(), s.xyz.size());
  EXPECT_EQ(0, std::memcmp(xyz.data(), s.xyz.data(), xyz.size() * sizeof(float)));
  Scan r = range_scan(10, 20, false, 0.0f);
  EXPECT_TRUE(has_range_geometry(r));
  const std::vector<float> a = scan_points(Exec{Backend::Serial, 1}, r);
  const std::vector<float> b = points_from_ranges(Exec{Backend::Serial, 1}, r);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(float)));
}

TEST(Points, BadInputThrows) {
  Scan s = range_scan(10, 20, false, 0.0f);
  s.source = "scan7.3d";
  s.range.pop_back();
  try {
    points_from_ranges(Exec{Backend::Serial, 1}, s);
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_EQ(e.subject(), "scan7.3d");
  }
  s = range_scan(10, 20, false, 0.0f);
  s.beams.tilt_angle.pop_back();
  EXPECT_THROW(points_from_ranges(Exec{Backend::Serial, 1}, s), Error);
  s = range_scan(10, 20, false, 0.0f);
  s.beams.beam_angle[3] = std::nanf("");
  EXPECT_THROW(points_from_ranges(Exec{Backend::Serial, 1}, s), Error);
  s = range_scan(10, 20, false, 0.0f);
  s.beams.axis_offset = INFINITY;
  EXPECT_THROW(points_from_ranges(Exec{Backend::Serial, 1}, s), Error);
  Scan x;
  x.resize(3, 3);
  x.xyz.pop_back();
  EXPECT_THROW(scan_points(Exec{Backend::Serial, 1}, x), Error);
}

class PointsBackends : public ::testing::TestWithParam<Backend> {};

TEST_P(PointsBackends, EqualsSerialOnEveryScene) {
  DUALMAP_SKIP_UNAVAILABLE(GetParam());
  std::vector<std::pair<std::string, Scan>> scans;
  scans.emplace_back("empty", range_scan(0, 0, false, 0.0f));
  scans.emplace_back("one_1x1", range_scan(1, 1, false, 0.05f));
  scans.emplace_back("row_1x361", range_scan(1, 361, false, 0.05f));
  scans.emplace_back("col_181x1", range_scan(181, 1, true, 0.05f));
  Scan nan = range_scan(20, 30, false, 0.0f);
  std::fill(nan.range.begin(), nan.range.end(), std::nanf(""));
  scans.emplace_back("all_nan", nan);
  Scan dup = range_scan(20, 30, false, 0.0f);
  std::fill(dup.range.begin(), dup.range.end(), 4.0f);
  std::fill(dup.beams.beam_angle.begin(), dup.beams.beam_angle.end(), 0.3f);
  scans.emplace_back("duplicates", dup);
  Scan far = range_scan(20, 30, true, 0.1f);
  for (float& r : far.range) r = r * 1e5f;  // up to 3e6 m
  scans.emplace_back("far_1e6", far);
  scans.emplace_back("sick_181x361", range_scan(181, 361, false, 0.05f));
  scans.emplace_back("rotating_226x360", range_scan(226, 360, true, 0.05f));
  for (const auto& [name, s] : scans) {
    SCOPED_TRACE(name);
    const std::vector<float> ref = points_from_ranges(Exec{Backend::Serial, 1}, s);
    ASSERT_EQ(ref.size(), 3 * s.size());
    for (int threads : {1, 2}) {
      const std::vector<float> xyz = points_from_ranges(Exec{GetParam(), threads}, s);
      ASSERT_EQ(xyz.size(), ref.size());
      // Bit-identical (NaN patterns included): same element function, -ffp-contract=off.
      // (memcmp of an empty scan's null data() is undefined behaviour: UBSan, docs/hardening.md)
      if (!xyz.empty()) {
        EXPECT_EQ(0, std::memcmp(xyz.data(), ref.data(), xyz.size() * sizeof(float)));
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllBackends, PointsBackends, ::testing::ValuesIn(scenes::kAllBackends),
                         scenes::backend_param_name);

}  // namespace
}  // namespace dualmap
