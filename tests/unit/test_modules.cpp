#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "strider/core/arena.hpp"
#include "strider/nav/route_follower.hpp"
#include "strider/nav/skid_steer.hpp"
#include "strider/perception/depth_summary.hpp"
#include "strider/perception/hit_grid.hpp"
#include "strider/perception/scan_projector.hpp"

namespace strider {
namespace {

using core::from_ms;

TEST(ScanProjector, TransformsValidReturnsAndCountsInvalid) {
  core::Arena arena("t");
  perception::ScanProjector p;
  ASSERT_TRUE(p.init(arena, 8));
  hal::LaserScannerInfo info;
  info.steps = 3;
  info.angle_min = static_cast<float>(-M_PI / 2);
  info.angle_increment = static_cast<float>(M_PI / 2);
  info.range_min = 0.1F;
  info.range_max = 10.0F;
  info.time_increment = 1000;
  std::vector<float> ranges{2.0F, std::numeric_limits<float>::quiet_NaN(), 0.05F};
  hal::LaserScan scan;
  scan.ranges = ranges;
  scan.count = 3;
  scan.stamp = 5000;
  // Sensor 1 m up, turned 90 degrees left: its -90 degree beam points along world +x.
  const core::Pose3 pose = core::Pose3::from_xyz_rpy(1, 2, 1, 0, 0, M_PI / 2);
  EXPECT_EQ(p.add_scan(info, scan, pose, 4), 1U);
  EXPECT_EQ(p.invalid_returns(), 2U);
  const perception::WorldPoint& w = p.points()[0];
  EXPECT_NEAR(w.x, 3.0, 1e-5);
  EXPECT_NEAR(w.y, 2.0, 1e-5);
  EXPECT_NEAR(w.z, 1.0, 1e-5);
  EXPECT_EQ(w.stamp, 5000);
  EXPECT_EQ(w.sensor, 4);
}

TEST(ScanProjector, FullBufferDropsAndCounts) {
  core::Arena arena("t");
  perception::ScanProjector p;
  ASSERT_TRUE(p.init(arena, 2));
  std::vector<hal::LidarPoint> pts(5, hal::LidarPoint{1, 0, 0, 0, 0, 0, 0});
  hal::LidarBatch b;
  b.points = pts;
  b.count = 5;
  EXPECT_EQ(p.add_lidar(b, core::Pose3{}, 1), 2U);
  EXPECT_EQ(p.dropped(), 3U);
}

TEST(DepthSummary, NearestInCentreAndValidShare) {
  hal::CameraIntrinsics k{8, 8, 5, 5, 4, 4, 0.001F};
  std::vector<std::uint16_t> depth(64, 0);
  std::vector<std::uint8_t> color(64 * 3, 0);
  for (int i = 0; i < 32; ++i) depth[static_cast<std::size_t>(i)] = 3000;
  depth[4 * 8 + 4] = 1500;  // centre
  hal::RgbdFrame f;
  f.depth = depth;
  f.color = color;
  const perception::DepthSummary s = perception::summarize_depth(f, k, 0.5F);
  EXPECT_NEAR(s.nearest_center_m, 1.5F, 1e-6);
  EXPECT_NEAR(s.valid_fraction, 33.0F / 64.0F, 1e-6);
}

TEST(SkidSteer, InverseForwardRoundTripAndSaturationKeepsCurvature) {
  const nav::SkidSteer k{0.11, 0.6, 7.0};
  const nav::SkidSteer::Wheels w = k.inverse({0.3, 0.5});
  EXPECT_NEAR(w.left, (0.3 - 0.15) / 0.11, 1e-12);
  EXPECT_NEAR(w.right, (0.3 + 0.15) / 0.11, 1e-12);
  const nav::VelocityCommand back = k.forward(w);
  EXPECT_NEAR(back.linear, 0.3, 1e-12);
  EXPECT_NEAR(back.angular, 0.5, 1e-12);
  // 2 m/s asks 18 rad/s of the wheels: both scaled to the 7 rad/s limit, same curvature.
  const nav::SkidSteer::Wheels s = k.inverse({2.0, 1.0});
  EXPECT_NEAR(std::max(std::fabs(s.left), std::fabs(s.right)), 7.0, 1e-12);
  const nav::VelocityCommand c = k.forward(s);
  EXPECT_NEAR(c.angular / c.linear, 0.5, 1e-12);
  core::Pose2 p{};
  for (int i = 0; i < 100; ++i) nav::integrate_odometry(p, {0.0, M_PI / 2}, 0.01);
  EXPECT_NEAR(p.yaw, M_PI / 2, 1e-9);  // a quarter turn in place
  EXPECT_NEAR(p.x, 0.0, 1e-12);
}

// The follower on an ideal unicycle: it turns the corner of an L route, keeps close to it and
// stops within tolerance of the end; progress grows to 1.
TEST(RouteFollower, FollowsAnLRouteToItsEnd) {
  core::Arena arena("t");
  nav::RouteFollower f;
  ASSERT_TRUE(f.init(arena, 4, nav::FollowerParams{}));
  const nav::Waypoint route[] = {{6, 0}, {6, 5}};
  ASSERT_TRUE(f.set_route({0, 0}, route, 2));
  EXPECT_DOUBLE_EQ(f.route_length(), 11.0);
  core::Pose2 p{0, 0, 0.3};  // starting a little off heading
  double worst = 0.0, last_progress = 0.0;
  int steps = 0;
  for (; steps < 10000 && !f.done(); ++steps) {
    const nav::VelocityCommand c = f.update(p);
    EXPECT_LE(c.linear, 0.3 + 1e-12);
    EXPECT_LE(std::fabs(c.angular), 0.8 + 1e-12);
    nav::integrate_odometry(p, c, 0.02);
    // Distance to the route: the nearer of its two segments.
    const double d1 = std::hypot(p.x - std::clamp(p.x, 0.0, 6.0), p.y);
    const double d2 = std::hypot(p.x - 6.0, p.y - std::clamp(p.y, 0.0, 5.0));
    const double off = std::min(d1, d2);
    if (steps > 150) worst = std::max(worst, off);  // after the initial heading correction
    EXPECT_GE(f.progress(), last_progress - 1e-12);
    last_progress = f.progress();
  }
  ASSERT_TRUE(f.done());
  EXPECT_LT(std::hypot(p.x - 6.0, p.y - 5.0), 0.26);
  EXPECT_LT(worst, 0.5);  // the corner is cut by less than the look-ahead
  EXPECT_DOUBLE_EQ(f.progress(), 1.0);
  EXPECT_LT(steps * 0.02, 11.0 / 0.3 * 1.6);
  const nav::VelocityCommand stop = f.update(p);
  EXPECT_EQ(stop.linear, 0.0);
  EXPECT_EQ(stop.angular, 0.0);
}

TEST(HitGrid, CountsPointsInItsHeightBandAndExtent) {
  core::Arena arena("t");
  perception::HitGrid g;
  ASSERT_TRUE(g.init(arena, 0.0, 0.0, 2.0, 1.0, 0.5, 0.1F, 2.0F));
  EXPECT_EQ(g.nx(), 4);
  EXPECT_EQ(g.ny(), 2);
  g.add(0.6F, 0.7F, 1.0F);
  g.add(0.6F, 0.7F, 1.5F);
  g.add(0.6F, 0.7F, 0.05F);  // floor: below the band
  g.add(3.0F, 0.5F, 1.0F);   // outside
  EXPECT_EQ(g.at(1, 1), 2);
  EXPECT_EQ(g.outside(), 1U);
}

}  // namespace
}  // namespace strider
