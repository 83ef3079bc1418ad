#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "strider/core/arena.hpp"
#include "strider/nav/command_limiter.hpp"
#include "strider/perception/depth_summary.hpp"
#include "strider/perception/scan_projector.hpp"

namespace strider {
namespace {

using core::from_ms;

nav::VelocityLimits test_limits(double accel) {
  nav::VelocityLimits lim;
  lim.max_linear = 0.5;
  lim.max_angular = 1.0;
  lim.max_linear_accel = accel;
  lim.max_angular_accel = 2.0 * accel;
  lim.command_timeout = from_ms(300);
  return lim;
}

TEST(CommandLimiter, NoCommandMeansStopped) {
  nav::CommandLimiter c(test_limits(1.0));
  EXPECT_EQ(c.update(from_ms(100), false).linear, 0.0);
  EXPECT_TRUE(c.timed_out());
}

TEST(CommandLimiter, SlewsAtTheAccelerationLimit) {
  nav::CommandLimiter c(test_limits(1.0));
  c.set_target({2.0, -5.0}, 0);
  (void)c.update(0, false);
  const nav::VelocityCommand out = c.update(from_ms(100), false);
  EXPECT_NEAR(out.linear, 0.1, 1e-12);    // 1 m/s^2 for 100 ms
  EXPECT_NEAR(out.angular, -0.2, 1e-12);  // 2 rad/s^2 for 100 ms
}

TEST(CommandLimiter, NeverExceedsTheSpeedLimits) {
  nav::CommandLimiter c(test_limits(100.0));
  c.set_target({2.0, -5.0}, 0);
  nav::VelocityCommand out{};
  for (int i = 0; i <= 4; ++i) out = c.update(from_ms(50 * i), false);
  EXPECT_DOUBLE_EQ(out.linear, 0.5);
  EXPECT_DOUBLE_EQ(out.angular, -1.0);
}

TEST(CommandLimiter, StopRequestDeceleratesAtTheLimit) {
  nav::CommandLimiter c(test_limits(1.0));
  nav::VelocityCommand out{};
  for (int i = 0; i <= 12; ++i) {
    c.set_target({0.5, 0.0}, from_ms(50 * i));
    out = c.update(from_ms(50 * i), false);
  }
  ASSERT_DOUBLE_EQ(out.linear, 0.5);
  out = c.update(from_ms(700), true);
  EXPECT_NEAR(out.linear, 0.4, 1e-12);
}

TEST(CommandLimiter, StaleCommandDecaysToZero) {
  nav::VelocityLimits lim;
  lim.max_linear_accel = 10.0;
  lim.max_angular_accel = 10.0;
  nav::CommandLimiter c(lim);
  c.set_target({0.5, 0.0}, 0);
  c.update(0, false);
  c.update(from_ms(200), false);
  EXPECT_GT(c.output().linear, 0.0);
  c.update(from_ms(400), false);  // 400 ms > 300 ms timeout
  EXPECT_TRUE(c.timed_out());
  EXPECT_EQ(c.output().linear, 0.0);
}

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

}  // namespace
}  // namespace strider
