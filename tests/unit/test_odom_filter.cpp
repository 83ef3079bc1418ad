// The odometry EKF: the gyro's bias learnt while standing and driving straight, slip detected
// when wheels and gyro disagree, wheels alone without a gyro, bad input refused.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "strider/perception/odom_filter.hpp"

namespace {

using strider::perception::OdomFilter;
using strider::perception::OdomFilterInput;

constexpr double kDt = 0.02;  // the 50 Hz control group

TEST(OdomFilter, LearnsTheGyroBiasAndHoldsTheHeading) {
  OdomFilter f;
  const double bias = 0.01;  // rad/s: 0.6 degrees a minute, uncorrected
  double raw_yaw = 0.0;
  for (int k = 0; k < 1000; ++k) {  // 20 s standing
    ASSERT_TRUE(f.step({kDt, 0.0, 0.0, true, bias * kDt}));
    raw_yaw += bias * kDt;
  }
  EXPECT_NEAR(f.bias(), bias, 0.001);
  for (int k = 0; k < 1000; ++k) {  // 20 s straight at 0.5 m/s, wheels a little noisy
    const double wheel_noise = 0.002 * std::sin(k * 0.7);
    ASSERT_TRUE(f.step({kDt, 0.5 * kDt, wheel_noise, true, bias * kDt}));
    raw_yaw += bias * kDt;
  }
  EXPECT_NEAR(f.pose().yaw, 0.0, 0.01);
  EXPECT_GT(std::fabs(raw_yaw), 0.39);  // what integrating the raw gyro would have done
  EXPECT_NEAR(f.pose().x, 10.0, 0.01);
  EXPECT_NEAR(f.pose().y, 0.0, 0.1);
  EXPECT_LT(f.bias_sigma(), 0.005);
  EXPECT_EQ(f.counters().slips, 0U);
}

TEST(OdomFilter, WheelsThatTurnWhileTheGyroDoesNotAreSlip) {
  OdomFilter f;
  for (int k = 0; k < 200; ++k) ASSERT_TRUE(f.step({kDt, 0.5 * kDt, 0.0, true, 0.0}));
  // One track spins on a wet floor: the wheels say 0.8 rad/s, the robot goes straight.
  for (int k = 0; k < 50; ++k) ASSERT_TRUE(f.step({kDt, 0.5 * kDt, 0.8 * kDt, true, 0.0}));
  EXPECT_GE(f.counters().slips, 45U);
  EXPECT_TRUE(f.slipping());
  EXPECT_NEAR(f.pose().yaw, 0.0, 0.005);
  EXPECT_NEAR(f.bias(), 0.0, 0.002);  // slip did not leak into the bias
  // A real turn, gyro and wheels agreeing (the wheels scrub a little): no slip.
  for (int k = 0; k < 100; ++k) ASSERT_TRUE(f.step({kDt, 0.2 * kDt, 0.55 * kDt, true, 0.5 * kDt}));
  EXPECT_FALSE(f.slipping());
  EXPECT_NEAR(f.pose().yaw, 1.0, 0.02);
}

TEST(OdomFilter, WheelsAloneWithoutAGyroAndBadInputRefused) {
  OdomFilter f;
  for (int k = 0; k < 100; ++k) ASSERT_TRUE(f.step({kDt, 0.01, 0.0157, false, 0.0}));
  EXPECT_NEAR(f.pose().yaw, 1.57, 1e-9);
  EXPECT_EQ(f.counters().wheel_only_steps, 100U);
  const auto before = f.pose();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(f.step({kDt, nan, 0.0, false, 0.0}));
  EXPECT_FALSE(f.step({kDt, 0.0, 0.0, true, std::numeric_limits<double>::infinity()}));
  EXPECT_FALSE(f.step({kDt, 25.0, 0.0, false, 0.0}));  // an encoder glitch: 1250 m/s
  EXPECT_EQ(f.counters().rejected_input, 3U);
  EXPECT_EQ(f.pose().x, before.x);
  EXPECT_EQ(f.pose().yaw, before.yaw);
  // A stalled cycle (2 s) still moves the robot by what the wheels rolled.
  ASSERT_TRUE(f.step({2.0, 1.0, 0.0, false, 0.0}));
  EXPECT_TRUE(std::isfinite(f.pose().x) && std::isfinite(f.yaw_sigma()));
  EXPECT_NEAR(std::hypot(f.pose().x - before.x, f.pose().y - before.y), 1.0, 1e-9);
}

}  // namespace
