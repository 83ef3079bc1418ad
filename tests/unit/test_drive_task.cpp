// The drive's tasks as the scheduler runs them (e-stop at 200 Hz, drive and CAN at 50 Hz) with
// four simulated CiA 402 drives on the simulated bus: the start-up hold, a press shorter than
// the e-stop task's period, the control group slipping, and the encoder odometry's rate.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <string>
#include <vector>

#include "control.hpp"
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

// The real robot's gate: no operator enable at start. The drives come up and stay without
// torque (no enable-operation controlword on the wire) until `enable` comes through the
// control port; `stop` latches a safe stop with quick-stop frames; `status` says so.
TEST(DriveTask, OperatorEnableAndStopThroughTheControlPort) {
  Stand s;
  s.drive.enable_at_start = false;
  core::Arena arena{"control"};
  ControlPort port;
  ASSERT_TRUE(port.init(arena, 8));
  port.drive = &s.drive;
  port.drive_status = &s.drive.status_out;
  HealthTask health;
  port.sensor_status = &health.status_out;
  s.run(3000, 0.3);
  EXPECT_EQ(s.drive.chain.state(), nav::SafetyState::kDisabled);
  for (const hal::CanFrame& f : s.wire()) {
    if (f.id >= 0x201 && f.id <= 0x204) {
      EXPECT_NE(co::get_u16(f.data) & 0x0F, 0x0F) << "enable operation before the operator's";
    }
  }
  char reply[kControlReplyMax];
  std::size_t n = handle_request(port, "status", 6, reply, sizeof reply);
  EXPECT_NE(std::string(reply, n).find("state=disabled"), std::string::npos) << reply;
  n = handle_request(port, "enable", 6, reply, sizeof reply);
  EXPECT_EQ(std::string(reply, n).substr(n - 3), "ok\n");
  s.run(1500, 0.3);
  EXPECT_EQ(s.drive.chain.state(), nav::SafetyState::kEnabled);
  EXPECT_NEAR(s.drive.command.linear, 0.3, 1e-9);
  (void)s.wire();
  n = handle_request(port, "stop\n", 5, reply, sizeof reply);
  s.run(40, 0.3);
  EXPECT_EQ(s.drive.chain.state(), nav::SafetyState::kSafeStop);
  EXPECT_EQ(s.drive.chain.cause(), nav::StopCause::kOperatorStop);
  int quick = 0;
  for (const hal::CanFrame& f : s.wire()) {
    if (f.id >= 0x201 && f.id <= 0x204 && co::get_u16(f.data) == co::kCwQuickStop) ++quick;
  }
  EXPECT_GE(quick, 4);
  n = handle_request(port, "status", 6, reply, sizeof reply);
  EXPECT_NE(std::string(reply, n).find("cause=operator stop"), std::string::npos) << reply;
  // The stop's cause is gone at once: once the wheels are at rest, the next enable resumes.
  s.run(2000, 0.3);
  EXPECT_EQ(s.drive.chain.state(), nav::SafetyState::kSafeStop);
  (void)handle_request(port, "enable", 6, reply, sizeof reply);
  s.run(1500, 0.3);
  EXPECT_EQ(s.drive.chain.state(), nav::SafetyState::kEnabled);
}

// Shutdown decelerates at the limits and reports done only once every wheel is at rest.
TEST(DriveTask, ShutdownDeceleratesToRestThenReportsDone) {
  Stand s;
  s.run(4000, 0.5);
  ASSERT_NEAR(s.drive.command.linear, 0.5, 1e-9);
  s.drive.request_shutdown();
  s.run(100, 0.5);
  EXPECT_FALSE(s.drive.shutdown_done());
  EXPECT_LT(s.drive.command.linear, 0.5);
  EXPECT_GT(s.drive.command.linear, 0.0);  // decelerating, not stopped dead
  s.run(3000, 0.5);
  EXPECT_TRUE(s.drive.shutdown_done());
  EXPECT_EQ(s.drive.command.linear, 0.0);
  for (const auto& d : s.drives) EXPECT_LT(std::fabs(d.velocity()), 0.05);
  // No enable is taken while shutting down.
  s.drive.request_enable();
  s.run(200, 0.5);
  EXPECT_EQ(s.drive.command.linear, 0.0);
}

// The odometry turns by the IMU's integrated yaw while it is fresh, by the wheels otherwise.
TEST(DriveTask, OdometryTurnsWithTheGyroWhileItIsFresh) {
  Stand s;
  core::SeqLock<ImuTask::Yaw> gyro;
  s.drive.imu_yaw = &gyro;
  s.run(3000, 0.0);
  // Straight on the wheels while the gyro says 0.2 rad/s (the wheels slip in a skid turn).
  double yaw = 0.0;
  for (int i = 0; i < 100; ++i) {
    yaw += 0.2 * 0.02;
    gyro.store({yaw, s.clock.now()});
    s.run(20, 0.3);
  }
  hal::PoseEstimate e;
  ASSERT_TRUE(s.drive.odometry.read(e).is_ok());
  EXPECT_NEAR(e.pose.yaw, 0.4, 0.03);
  EXPECT_GT(s.drive.odometry_imu_cycles, 90U);
  // The gyro goes silent: the wheels' own turn (none) takes over.
  const std::uint64_t wheel_before = s.drive.odometry_wheel_cycles;
  s.run(1000, 0.3);
  ASSERT_TRUE(s.drive.odometry.read(e).is_ok());
  EXPECT_NEAR(e.pose.yaw, 0.4, 0.03);
  EXPECT_GT(s.drive.odometry_wheel_cycles, wheel_before + 40);
}

}  // namespace
}  // namespace strider::app
