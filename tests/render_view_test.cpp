// choose_render_view (host/dualmap/dual_map_io.hpp): the picture's viewpoint from the map's
// content, on synthetic geometry with known answers.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "host/dualmap/dual_map_io.hpp"

namespace dualmap {
namespace {

/// n random points in the box lo..hi.
std::vector<float> box_points(std::mt19937& rng, const Eigen::Vector3d& lo,
                              const Eigen::Vector3d& hi, int n) {
  std::vector<float> xyz;
  for (int i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a)
      xyz.push_back(static_cast<float>(std::uniform_real_distribution<double>(lo[a], hi[a])(rng)));
  return xyz;
}

TEST(RenderView, RoomIsSeenFromAboveTheSensorsCornerWithTheNearWallsCut) {
  std::mt19937 rng(3);
  const auto xyz = box_points(rng, {-3, -2.5, 0}, {3, 2.5, 3}, 20000);
  const RenderView middle = choose_render_view(xyz, {Eigen::Vector3d(0.2, 0.1, 1.2)});
  EXPECT_LT(middle.eye.x(), middle.centre.x());  // the default -x,-y corner
  EXPECT_LT(middle.eye.y(), middle.centre.y());
  EXPECT_GT(middle.eye.z(), middle.centre.z() + middle.radius);
  EXPECT_GT(middle.near, 0.0);
  EXPECT_NEAR(middle.radius, Eigen::Vector3d(5.4, 4.5, 2.7).norm() / 2, 0.2);  // central 90%
  // A sensor near the +x,+y corner: the view comes from that corner.
  const RenderView corner = choose_render_view(xyz, {Eigen::Vector3d(2.5, 2.0, 1.2)});
  EXPECT_GT(corner.eye.x(), corner.centre.x());
  EXPECT_GT(corner.eye.y(), corner.centre.y());
}

TEST(RenderView, StreetScannedFromItsEndIsSeenFromBehindTheSensor) {
  std::mt19937 rng(5);
  auto xyz = box_points(rng, {0, -1, 0}, {30, 12, 0.2}, 20000);   // ground ahead of the scanner
  const auto wall = box_points(rng, {0, -1.2, 0}, {30, -1, 8}, 20000);
  xyz.insert(xyz.end(), wall.begin(), wall.end());
  const Eigen::Vector3d sensor(0, 0, 1.5);
  const RenderView v = choose_render_view(xyz, {sensor});
  EXPECT_LT(v.eye.x(), sensor.x());  // behind the scanner, which looks along +x
  EXPECT_GT(v.eye.z(), v.centre.z());
  EXPECT_EQ(v.near, 0.0);  // nothing cut: the sensor's surroundings stay
}

TEST(RenderView, FarOutliersDoNotShrinkThePicture) {
  std::mt19937 rng(7);
  auto xyz = box_points(rng, {-3, -2.5, 0}, {3, 2.5, 3}, 20000);
  for (int i = 0; i < 50; ++i) xyz.insert(xyz.end(), {100.0f + i, -80.0f, 40.0f});
  const RenderView v = choose_render_view(xyz, {Eigen::Vector3d(0, 0, 1.2)});
  EXPECT_LT(v.radius, 5.0);
  EXPECT_LT(v.centre.norm(), 2.5);
  EXPECT_EQ(choose_render_view({}, {}).radius, 0.5);  // nothing to see: the default view
}

}  // namespace
}  // namespace dualmap
