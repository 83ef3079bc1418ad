// The robot's pose estimate outside the sensors: the map-frame pose every task reads between
// scans (MapPose) and the report's trajectory metric (ATE / RPE against the truth).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "localization.hpp"
#include "strider/app/trajectory_eval.hpp"

namespace strider::app {
namespace {

class FixedOdometry final : public hal::PoseSource {
 public:
  hal::PoseEstimate value{};
  bool valid = false;
  core::Status read(hal::PoseEstimate& out) override {
    if (!valid) return core::Status::no_data();
    out = value;
    return core::Status::ok();
  }
};

TEST(MapPose, FollowsTheOdometryFromTheStartThenFromEachScanAndIgnoresAGlitch) {
  FixedOdometry odom;
  MapPose pose;
  const core::Pose2 start{2.0, 1.0, M_PI / 2};
  pose.bind(&odom, start, 1.0, 2.0);
  hal::PoseEstimate out;
  EXPECT_FALSE(pose.read(out).is_ok());  // no odometry yet
  odom.valid = true;
  odom.value = {{1.0, 0.0, 0.0}, core::from_seconds(1.0)};
  ASSERT_TRUE(pose.read(out).is_ok());
  // One metre forward from a start facing +y.
  EXPECT_NEAR(out.pose.x, 2.0, 1e-9);
  EXPECT_NEAR(out.pose.y, 2.0, 1e-9);
  // A scan put the robot at (5, 5), heading +x, when odometry said (1, 0, 0).
  pose.publish({5.0, 5.0, 0.0}, {1.0, 0.0, 0.0}, core::from_seconds(1.0));
  odom.value = {{1.0, 0.1, 0.0}, core::from_seconds(1.2)};  // 0.1 m to the robot's left
  ASSERT_TRUE(pose.read(out).is_ok());
  EXPECT_NEAR(out.pose.x, 5.0, 1e-9);
  EXPECT_NEAR(out.pose.y, 5.1, 1e-9);
  EXPECT_EQ(out.stamp, core::from_seconds(1.2));
  // 3 m in 0.2 s is beyond twice the robot's speed: the pose stays at the scan's.
  odom.value = {{4.0, 0.0, 0.0}, core::from_seconds(1.2)};
  ASSERT_TRUE(pose.read(out).is_ok());
  EXPECT_NEAR(out.pose.x, 5.0, 1e-9);
  EXPECT_NEAR(out.pose.y, 5.0, 1e-9);
  EXPECT_EQ(pose.glitches(), 1U);
}

std::vector<StampedPose> straight(double offset_y, double yaw_rate_error) {
  std::vector<StampedPose> v;
  for (int k = 0; k <= 200; ++k) {
    const double t = 0.05 * k;
    v.push_back({core::from_seconds(t), {0.5 * t, offset_y, yaw_rate_error * t}});
  }
  return v;
}

class CountingClock final : public hal::Clock {
 public:
  [[nodiscard]] core::TimeNs now() const override { return t_ += 1000; }
  void sleep_until(core::TimeNs /*deadline*/) override {}

 private:
  mutable core::TimeNs t_ = 0;
};

// A 6 x 4 m room seen from (x, 0) heading +x, 361 beams over 180 degrees.
void room_scan(double x, std::vector<float>& r, const hal::LaserScannerInfo& in) {
  for (std::uint32_t i = 0; i < in.steps; ++i) {
    const double a = in.angle_min + i * static_cast<double>(in.angle_increment);
    const double c = std::cos(a), s = std::sin(a);
    double t = 1e9;
    if (c > 1e-9) t = std::min(t, (3.0 - x) / c);
    if (c < -1e-9) t = std::min(t, (-3.0 - x) / c);
    if (s > 1e-9) t = std::min(t, 2.0 / s);
    if (s < -1e-9) t = std::min(t, -2.0 / s);
    r[i] = static_cast<float>(t);
  }
}

TEST(LocalizationTask, StandingScansAreHeldFasterOnesRateLimitedAndABacklogSkipsToTheNewest) {
  hal::LaserScannerInfo in;
  in.steps = 361;
  in.angle_min = static_cast<float>(-M_PI / 2);
  in.angle_increment = static_cast<float>(M_PI / 360);
  in.range_min = 0.05F;
  in.range_max = 20.0F;
  in.scan_period = core::from_ms(25);
  in.time_increment = 0;
  perception::SlamParams p;
  p.submap_cells = 200;
  p.scans_per_submap = 20;
  p.max_nodes = 200;
  p.submap_bytes = 4u << 20;
  p.loop_closure = false;
  auto task = std::make_unique<LocalizationTask>();
  core::ErrorText err;
  ASSERT_TRUE(task->init(p, 8, 1000, in, core::Pose3{}, "horizontal_lidar", nullptr, err))
      << err.text;
  FixedOdometry odom;
  CountingClock cpu;
  task->odometry = &odom;
  task->cpu_clock = &cpu;
  task->pose.bind(&odom, {}, 2.0, 4.0);
  std::vector<float> r(in.steps);
  hal::LaserScan scan;
  scan.ranges = r;
  scan.count = in.steps;
  auto step = [&](int k, double x) {
    const core::TimeNs t = k * in.scan_period;
    odom.valid = true;
    odom.value = {{x, 0.0, 0.0}, t};
    room_scan(x, r, in);
    scan.stamp = t;
    task->offer(scan);
    task->run(t);
  };
  // Standing for 2 s (80 scans): matched at the start and then every 0.5 s only.
  int k = 0;
  for (; k < 80; ++k) step(k, 0.0);
  EXPECT_EQ(task->counters.processed, 4U);
  EXPECT_EQ(task->counters.still_skipped, 76U);
  // Driving at 0.4 m/s: every scan matched (40 Hz allowed).
  for (int i = 0; i < 40; ++i, ++k) step(k, 0.01 * (i + 1));
  EXPECT_EQ(task->counters.processed, 44U);
  // At most 10 matches a second: three scans of four follow the odometry from the last match.
  task->min_interval = static_cast<core::TimeNs>(0.9e9 / 10.0);
  for (int i = 0; i < 40; ++i, ++k) step(k, 0.4 + 0.01 * (i + 1));
  EXPECT_EQ(task->counters.processed, 54U);
  EXPECT_EQ(task->counters.rate_skipped, 30U);
  hal::PoseEstimate est;
  ASSERT_TRUE(task->pose.read(est).is_ok());
  EXPECT_NEAR(est.pose.x, 0.8, 0.03);  // the room's end wall pins x
  EXPECT_NEAR(est.pose.y, 0.0, 0.03);
  // Three scans queued before the localizer runs: only the newest is matched.
  task->min_interval = 0;
  for (int i = 0; i < 3; ++i, ++k) {
    const double x = 0.8 + 0.01 * (i + 1);
    odom.value = {{x, 0.0, 0.0}, k * in.scan_period};
    room_scan(x, r, in);
    scan.stamp = k * in.scan_period;
    task->offer(scan);
  }
  task->run(k * in.scan_period);
  EXPECT_EQ(task->counters.behind_skipped, 2U);
  EXPECT_EQ(task->counters.processed, 55U);
  EXPECT_EQ(task->queue_full.load(), 0U);
  EXPECT_EQ(task->samples.size(), 80U + 40U + 40U + 1U);  // one per scan taken from the ring
}

TEST(TrajectoryError, ZeroOnTheTruthAConstantOffsetIsAbsoluteNotRelative) {
  const std::vector<StampedPose> truth = straight(0.0, 0.0);
  const TrajectoryError same = trajectory_error(truth, truth);
  EXPECT_EQ(same.samples, truth.size());
  EXPECT_NEAR(same.ate_rmse_m, 0.0, 1e-12);
  EXPECT_GT(same.rpe_pairs, 150U);
  EXPECT_NEAR(same.rpe_trans_m, 0.0, 1e-12);
  const TrajectoryError shifted = trajectory_error(straight(0.1, 0.0), truth);
  EXPECT_NEAR(shifted.ate_rmse_m, 0.1, 1e-9);
  EXPECT_NEAR(shifted.ate_max_m, 0.1, 1e-9);
  EXPECT_NEAR(shifted.rpe_trans_m, 0.0, 1e-9);  // the motion itself is right
  // A heading that drifts 0.01 rad/s: 0.5 m/s over 1 m (2 s) turns 0.02 rad too much.
  const TrajectoryError drift = trajectory_error(straight(0.0, 0.01), truth);
  EXPECT_NEAR(drift.rpe_rot_deg, 0.02 * 180.0 / M_PI, 0.03);  // within one sample's turn
  EXPECT_NEAR(drift.yaw_max_deg, 0.1 * 180.0 / M_PI, 1e-6);
}

TEST(TrajectoryError, InterpolatesTheTruthAndSkipsEstimatesOutsideIt) {
  const std::vector<StampedPose> truth = {{core::from_seconds(1.0), {0.0, 0.0, 0.0}},
                                          {core::from_seconds(2.0), {1.0, 0.0, 0.0}}};
  const std::vector<StampedPose> est = {{core::from_seconds(0.5), {9.0, 9.0, 0.0}},
                                        {core::from_seconds(1.5), {0.5, 0.2, 0.0}},
                                        {core::from_seconds(2.5), {9.0, 9.0, 0.0}}};
  const TrajectoryError e = trajectory_error(est, truth);
  EXPECT_EQ(e.samples, 1U);
  EXPECT_NEAR(e.ate_max_m, 0.2, 1e-9);
  EXPECT_EQ(trajectory_error(est, {}).samples, 0U);
}

}  // namespace
}  // namespace strider::app
