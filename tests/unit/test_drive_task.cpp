// The drive's tasks as the scheduler runs them (e-stop at 200 Hz, drive and CAN at 50 Hz) with
// four simulated CiA 402 drives on the simulated bus: the start-up hold, a press shorter than
// the e-stop task's period, the control group slipping, and the encoder odometry's rate.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <vector>

#include "strider/hal/canopen/protocol.hpp"
#include "strider/hal/sim/sim_can.hpp"
#include "strider/hal/sim/sim_cia402.hpp"
#include "strider/hal/sim/sim_clock.hpp"
#include "strider/hal/sim/sim_gpio.hpp"
#include "tasks.hpp"

namespace strider::app {
namespace {

using core::from_ms;
namespace co = hal::canopen;

struct Stand {
  core::Arena arena{"t"};
  hal::sim::SimClock clock;
  hal::sim::SimCanNetwork net{clock};
  hal::sim::SimCanBus* host = net.attach(arena, 1024);
  hal::sim::SimCanBus* tap = net.attach(arena, 8192);
  hal::sim::SimCia402Drive drives[4];
  co::Cia402Master master;
  hal::sim::SimGpioInput estop_line{clock, false};
  hal::sim::SimGpioOutput enable;
  EventLog events;
  EstopTask estop;
  CanTask can;
  DriveTask drive{nav::VelocityLimits{}};
  std::atomic<std::uint64_t> slips{0};

  Stand() {
    co::DriveSpec specs[4];
    for (int i = 0; i < 4; ++i) {
      hal::sim::SimDriveConfig c;
      c.node_id = static_cast<std::uint8_t>(i + 1);
      drives[i].attach(c, net.attach(arena, 256));
      drives[i].power_on(0);
      specs[i] = {c.node_id, 12000.0, i < 2 ? 1 : -1};
      drive.left[i] = i < 2;
    }
    EXPECT_TRUE(master.init(*host, specs, co::MasterConfig{}).is_ok());
    EXPECT_TRUE(estop_line.init(arena, 16));
    EXPECT_TRUE(events.init(arena, 512));
    estop.input = &estop_line;
    estop.drives = &master;
    estop.events = &events;
    estop.clock = &clock;
    can.bus = host;
    can.drives = &master;
    can.events = &events;
    drive.can = &can;
    drive.estop = &estop;
    drive.motor_enable = &enable;
    drive.events = &events;
    drive.control_slips = &slips;
  }
  // 1 ms steps: drives every step, e-stop every 5 ms, command + drive + CAN every 20 ms.
  void run(int ms, double v) {
    for (int i = 0; i < ms; ++i) {
      clock.advance(from_ms(1));
      const core::TimeNs now = clock.now();
      for (auto& d : drives) d.step(now, 0.001, enable.last_written());
      if (now % from_ms(5) == 0) estop.run(now);
      if (now % from_ms(20) == 0) {
        drive.limiter.set_target({v, 0.0}, now);
        drive.run(now);
        can.run(now);
      }
    }
  }
  std::vector<hal::CanFrame> wire() {
    std::vector<hal::CanFrame> out;
    hal::CanFrame f;
    while (tap->receive(f).is_ok()) out.push_back(f);
    return out;
  }
};

TEST(DriveTask, NoMotionUntilTheDrivesAreUpThenTheStartEnables) {
  Stand s;
  s.run(200, 0.3);
  EXPECT_EQ(s.drive.chain.state(), nav::SafetyState::kWaiting);
  EXPECT_EQ(s.drive.command.linear, 0.0);
  s.run(3000, 0.3);
  EXPECT_EQ(s.drive.chain.state(), nav::SafetyState::kEnabled);
  EXPECT_EQ(s.drive.chain.enables(), 1U);
  EXPECT_NEAR(s.drive.command.linear, 0.3, 1e-9);
  EXPECT_NEAR(s.master.status(0).velocity, 0.3 / s.drive.kinematics.wheel_radius, 0.1);
}

// A press shorter than the e-stop task's 5 ms period: its edge is still seen, the drives get
// their quick-stop frames from the e-stop task at once (not a control cycle later), the stop
// latches and the motor-enable line drops.
TEST(DriveTask, AnEstopPulseShorterThanThePeriodStillStopsEveryDrive) {
  Stand s;
  s.run(3000, 0.3);
  ASSERT_EQ(s.drive.chain.state(), nav::SafetyState::kEnabled);
  (void)s.wire();
  s.run(1, 0.3);  // now at t = ...1 ms: between e-stop task runs
  s.estop_line.set(true);
  s.run(1, 0.3);
  s.estop_line.set(false);
  s.run(3, 0.3);  // the e-stop task runs within these 3 ms, the control task does not
  const std::vector<hal::CanFrame> w = s.wire();
  int quick = 0;
  for (const hal::CanFrame& f : w) {
    if (f.id >= 0x201 && f.id <= 0x204 && co::get_u16(f.data) == co::kCwQuickStop) ++quick;
  }
  EXPECT_EQ(quick, 4);
  EXPECT_EQ(s.estop.presses, 1U);
  s.run(40, 0.3);
  EXPECT_EQ(s.drive.chain.state(), nav::SafetyState::kSafeStop);
  EXPECT_EQ(s.drive.chain.cause(), nav::StopCause::kEstop);
  s.run(2000, 0.3);
  EXPECT_EQ(s.drive.chain.state(), nav::SafetyState::kSafeStop);  // released, but latched
  for (const auto& d : s.drives) EXPECT_EQ(d.velocity(), 0.0);
  s.drive.request_enable();
  s.run(1500, 0.3);
  EXPECT_EQ(s.drive.chain.state(), nav::SafetyState::kEnabled);
  EXPECT_NEAR(s.drive.command.linear, 0.3, 1e-9);
}

// The control group slips: more than slip_limit (3) slips within one second stop the robot;
// as many spread over longer do not.
TEST(DriveTask, ControlGroupSlipsBeyondTheLimitQuickStop) {
  Stand s;
  s.run(3000, 0.3);
  ASSERT_EQ(s.drive.chain.state(), nav::SafetyState::kEnabled);
  for (int i = 0; i < 4; ++i) {
    s.slips.fetch_add(1);
    s.run(400, 0.3);  // four slips 0.4 s apart: at most three in any second
  }
  EXPECT_EQ(s.drive.chain.state(), nav::SafetyState::kEnabled);
  for (int i = 0; i < 4; ++i) {
    s.slips.fetch_add(1);
    s.run(100, 0.3);
  }
  EXPECT_EQ(s.drive.chain.state(), nav::SafetyState::kSafeStop);
  EXPECT_EQ(s.drive.chain.cause(), nav::StopCause::kControlSlip);
}

// Odometry from the encoders once per control cycle: 50 Hz, and it measures the distance.
TEST(DriveTask, EncoderOdometryAtTheControlRate) {
  Stand s;
  s.run(3000, 0.3);
  const std::uint64_t n0 = s.drive.odometry.updates();
  const double d0 = s.drive.odometry_distance;
  s.run(2000, 0.3);
  EXPECT_EQ(s.drive.odometry.updates() - n0, 100U);  // 2 s at 50 Hz
  EXPECT_NEAR(s.drive.odometry_distance - d0, 0.6, 0.03);
  hal::PoseEstimate e;
  ASSERT_TRUE(s.drive.odometry.read(e).is_ok());
  EXPECT_GT(e.pose.x, 0.5);
  EXPECT_NEAR(e.pose.y, 0.0, 1e-6);
}

}  // namespace
}  // namespace strider::app
