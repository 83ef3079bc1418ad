// The drive stack above the protocol: the jerk-limited command limiter, every transition of the
// safety chain, the ODrive CANSimple master against the simulated axis (byte for byte where the
// protocol is fixed), and the SocketCAN / libgpiod backends' decoding and error paths.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "strider/core/rng.hpp"
#include "strider/hal/linux/gpiod_lines.hpp"
#include "strider/hal/linux/socket_can.hpp"
#include "strider/hal/odrive/odrive_master.hpp"
#include "strider/hal/sim/sim_can.hpp"
#include "strider/hal/sim/sim_clock.hpp"
#include "strider/hal/sim/sim_odrive.hpp"
#include "strider/nav/command_limiter.hpp"
#include "strider/nav/safety_chain.hpp"

namespace strider {
namespace {

using core::from_ms;
using hal::DriveRequest;
using nav::SafetyState;
using nav::StopCause;

nav::VelocityLimits limits() {
  nav::VelocityLimits l;
  l.max_linear = 0.7;
  l.max_angular = 2.0;
  l.max_linear_accel = 0.8;
  l.max_angular_accel = 3.0;
  l.max_linear_jerk = 4.0;
  l.max_angular_jerk = 15.0;
  l.command_timeout = from_ms(300);
  return l;
}

// ---------------------------------------------------------------------------------------------
// Command limiter

TEST(CommandLimiter, NoCommandMeansStopped) {
  nav::CommandLimiter c(limits());
  EXPECT_EQ(c.update(from_ms(100), false).linear, 0.0);
  EXPECT_TRUE(c.timed_out());
  EXPECT_TRUE(c.stale(from_ms(100)));
}

// Random targets at the 50 Hz control rate: speed, acceleration and jerk stay within their
// limits every step, whatever is asked.
TEST(CommandLimiter, SpeedAccelerationAndJerkLimitsHoldForAnyTargets) {
  const nav::VelocityLimits l = limits();
  nav::CommandLimiter c(l);
  core::Rng rng(3);
  const core::TimeNs dt = from_ms(20);
  nav::VelocityCommand prev{}, prev_acc{}, target{};
  double max_v = 0.0;
  int landings = 0;
  for (int i = 1; i < 5000; ++i) {
    const core::TimeNs now = i * dt;
    if (i % 37 == 0) target = {6.0 * rng.uniform() - 3.0, 12.0 * rng.uniform() - 6.0};
    if (i % 83 < 70) c.set_target(target, now);  // and now and then no command: it goes stale
    const nav::VelocityCommand out = c.update(now, i % 401 < 20);
    const double s = 0.02;
    const double acc_v = (out.linear - prev.linear) / s, acc_w = (out.angular - prev.angular) / s;
    EXPECT_LE(std::fabs(out.linear), l.max_linear + 1e-9);
    EXPECT_LE(std::fabs(out.angular), l.max_angular + 1e-9);
    EXPECT_LE(std::fabs(acc_v), l.max_linear_accel + 1e-9) << i;
    EXPECT_LE(std::fabs(acc_w), l.max_angular_accel + 1e-9) << i;
    // The landing step may cut the acceleration to zero at once (it reached the target), and
    // the speed clamp may cut it at the limit; everywhere else the jerk bound holds.
    const bool landing =
        c.acceleration().linear == 0.0 || std::fabs(std::fabs(out.linear) - l.max_linear) < 1e-12;
    if (std::fabs(acc_v - prev_acc.linear) > l.max_linear_jerk * s + 1e-9) {
      EXPECT_TRUE(landing) << i;
      ++landings;
    }
    max_v = std::fmax(max_v, std::fabs(out.linear));
    prev = out;
    prev_acc = {acc_v, acc_w};
  }
  EXPECT_GT(max_v, 0.6);     // it did move: the limits were exercised, not just never reached
  EXPECT_LT(landings, 250);  // the exemption is the exception (5 % of the steps)
}

// A step to full speed: reached without overshoot, acceleration ramped at the jerk limit.
TEST(CommandLimiter, StepReachesTheTargetWithoutOvershoot) {
  nav::CommandLimiter c(limits());
  nav::VelocityCommand out{};
  double peak_acc = 0.0, prev = 0.0;
  int reached = -1;
  for (int i = 0; i <= 150; ++i) {
    c.set_target({0.5, 0.0}, from_ms(20 * i));
    out = c.update(from_ms(20 * i), false);
    EXPECT_LE(out.linear, 0.5 + 1e-12);
    peak_acc = std::fmax(peak_acc, (out.linear - prev) / 0.02);
    prev = out.linear;
    if (reached < 0 && out.linear == 0.5) reached = i;
  }
  ASSERT_GT(reached, 0);
  // 0.5 m/s at 0.8 m/s^2 with 0.2 s ramps at either end: about 0.83 s, not the 0.63 s of an
  // acceleration-only ramp.
  EXPECT_GT(reached * 0.02, 0.75);
  EXPECT_LT(reached * 0.02, 1.0);
  EXPECT_NEAR(peak_acc, 0.8, 1e-9);
}

TEST(CommandLimiter, StaleCommandDeceleratesToZeroAtTheLimits) {
  nav::CommandLimiter c(limits());
  for (int i = 0; i <= 100; ++i) {
    c.set_target({0.5, 0.0}, from_ms(20 * i));
    (void)c.update(from_ms(20 * i), false);
  }
  ASSERT_DOUBLE_EQ(c.output().linear, 0.5);
  // No fresh command after t = 2.0 s: stale once 300 ms have passed.
  EXPECT_FALSE(c.stale(from_ms(2000 + 300)));
  EXPECT_TRUE(c.stale(from_ms(2000 + 320)));
  int steps = 0;
  for (int i = 101; i < 300 && c.output().linear > 0.0; ++i, ++steps) {
    (void)c.update(from_ms(20 * i), false);
  }
  EXPECT_EQ(c.output().linear, 0.0);
  EXPECT_TRUE(c.timed_out());
  // 300 ms coasting on the stale target, then about 0.83 s of braking.
  EXPECT_GT(steps * 0.02, 1.0);
  EXPECT_LT(steps * 0.02, 1.3);
}

TEST(CommandLimiter, ResetZeroesAtOnce) {
  nav::CommandLimiter c(limits());
  for (int i = 0; i <= 100; ++i) {
    c.set_target({0.5, 1.0}, from_ms(20 * i));
    (void)c.update(from_ms(20 * i), false);
  }
  c.reset();
  EXPECT_EQ(c.output().linear, 0.0);
  EXPECT_EQ(c.output().angular, 0.0);
  EXPECT_EQ(c.acceleration().linear, 0.0);
}

// ---------------------------------------------------------------------------------------------
// Safety chain

nav::SafetyInputs healthy() {
  nav::SafetyInputs in;
  in.estop = false;
  in.drives_ready = true;
  in.drives_enabled = true;
  in.wheels_stopped = false;
  in.command_timed_out = false;
  return in;
}

// Walks the chain to "enabled" through its start-up.
nav::SafetyChain enabled_chain() {
  nav::SafetyChain c;
  nav::SafetyInputs in = healthy();
  (void)c.update(0, in);
  in.enable_request = true;
  (void)c.update(from_ms(20), in);
  EXPECT_EQ(c.state(), SafetyState::kEnabled);
  return c;
}

TEST(SafetyChain, NoMotionUntilDrivesAreUpEstopReleasedAndMotionEnabled) {
  nav::SafetyChain c;
  nav::SafetyInputs in = healthy();
  in.drives_ready = false;
  in.drives_enabled = false;
  in.enable_request = true;  // an enable before the drives are up is not remembered
  nav::SafetyDecision d = c.update(0, in);
  EXPECT_EQ(c.state(), SafetyState::kWaiting);
  EXPECT_TRUE(d.hold);
  EXPECT_EQ(d.request, DriveRequest::kDisable);
  // Drives up, but the e-stop is pressed: still waiting, and quick stop is what is asked.
  in = healthy();
  in.estop = true;
  d = c.update(from_ms(20), in);
  EXPECT_EQ(c.state(), SafetyState::kWaiting);
  EXPECT_EQ(d.request, DriveRequest::kQuickStop);
  // Released: ready, without torque, waiting for the enable.
  in.estop = false;
  d = c.update(from_ms(40), in);
  EXPECT_EQ(c.state(), SafetyState::kDisabled);
  EXPECT_EQ(d.request, DriveRequest::kDisable);
  EXPECT_TRUE(d.hold);
  d = c.update(from_ms(60), in);
  EXPECT_EQ(c.state(), SafetyState::kDisabled);
  in.enable_request = true;
  d = c.update(from_ms(80), in);
  EXPECT_EQ(c.state(), SafetyState::kEnabled);
  EXPECT_EQ(d.request, DriveRequest::kEnable);
  EXPECT_FALSE(d.hold);
  EXPECT_EQ(c.enables(), 1U);
}

TEST(SafetyChain, EnabledHoldsUntilEveryDriveProducesTorque) {
  nav::SafetyChain c = enabled_chain();
  nav::SafetyInputs in = healthy();
  in.drives_enabled = false;  // walking the power state machine up
  const nav::SafetyDecision d = c.update(from_ms(40), in);
  EXPECT_EQ(d.request, DriveRequest::kEnable);
  EXPECT_TRUE(d.hold);
}

// Every latching cause: quick stop on all drives, then held without torque once the wheels
// are at rest; the cause clearing alone does not resume; an enable does, only then.
TEST(SafetyChain, EveryLatchedCauseQuickStopsAndNeedsClearAndEnable) {
  struct Case {
    StopCause cause;
    void (*set)(nav::SafetyInputs&, bool);
  };
  const Case cases[] = {
      {StopCause::kEstop, [](nav::SafetyInputs& i, bool on) { i.estop = on; }},
      {StopCause::kBusOff, [](nav::SafetyInputs& i, bool on) { i.bus_off = on; }},
      {StopCause::kHeartbeatLost, [](nav::SafetyInputs& i, bool on) { i.heartbeat_lost = on; }},
      {StopCause::kDriveFault, [](nav::SafetyInputs& i, bool on) { i.drive_fault = on; }},
      {StopCause::kControlSlip, [](nav::SafetyInputs& i, bool on) { i.control_slip = on; }},
      {StopCause::kOperatorStop, [](nav::SafetyInputs& i, bool on) { i.operator_stop = on; }},
  };
  for (const Case& k : cases) {
    SCOPED_TRACE(nav::stop_cause_name(k.cause));
    nav::SafetyChain c = enabled_chain();
    nav::SafetyInputs in = healthy();
    k.set(in, true);
    nav::SafetyDecision d = c.update(from_ms(100), in);
    EXPECT_EQ(c.state(), SafetyState::kSafeStop);
    EXPECT_EQ(c.cause(), k.cause);
    EXPECT_EQ(d.cause, k.cause);
    EXPECT_EQ(d.request, DriveRequest::kQuickStop);
    EXPECT_TRUE(d.hold);
    EXPECT_TRUE(c.changed());
    EXPECT_EQ(c.stops(k.cause), 1U);
    // An enable while the cause is present is refused.
    in.enable_request = true;
    d = c.update(from_ms(120), in);
    EXPECT_EQ(c.state(), SafetyState::kSafeStop);
    EXPECT_EQ(c.enables_refused(), 1U);
    in.enable_request = false;
    // Wheels at rest: held without torque (so faults can be reset), except under the e-stop.
    in.wheels_stopped = true;
    d = c.update(from_ms(140), in);
    EXPECT_EQ(d.request,
              k.cause == StopCause::kEstop ? DriveRequest::kQuickStop : DriveRequest::kDisable);
    // Cause gone: still stopped.
    k.set(in, false);
    d = c.update(from_ms(160), in);
    EXPECT_EQ(c.state(), SafetyState::kSafeStop);
    EXPECT_EQ(d.request, DriveRequest::kDisable);
    EXPECT_TRUE(d.hold);
    // The explicit enable.
    in.enable_request = true;
    in.wheels_stopped = false;
    d = c.update(from_ms(180), in);
    EXPECT_EQ(c.state(), SafetyState::kEnabled);
    EXPECT_EQ(d.request, DriveRequest::kEnable);
    EXPECT_EQ(c.enables(), 2U);
  }
}

TEST(SafetyChain, EnableIsRefusedWhileTheDrivesAreNotReady) {
  nav::SafetyChain c = enabled_chain();
  nav::SafetyInputs in = healthy();
  in.heartbeat_lost = true;
  (void)c.update(from_ms(100), in);
  in.heartbeat_lost = false;
  in.drives_ready = false;  // the lost drive is still being configured again
  in.enable_request = true;
  (void)c.update(from_ms(120), in);
  EXPECT_EQ(c.state(), SafetyState::kSafeStop);
  EXPECT_EQ(c.enables_refused(), 1U);
}

TEST(SafetyChain, TheEstopNamesTheStopWhenSeveralCausesComeTogether) {
  nav::SafetyChain c = enabled_chain();
  nav::SafetyInputs in = healthy();
  in.bus_off = true;
  in.heartbeat_lost = true;
  in.estop = true;
  (void)c.update(from_ms(100), in);
  EXPECT_EQ(c.cause(), StopCause::kEstop);
}

TEST(SafetyChain, DisabledRobotAlsoLatchesAStop) {
  nav::SafetyChain c;
  nav::SafetyInputs in = healthy();
  (void)c.update(0, in);
  ASSERT_EQ(c.state(), SafetyState::kDisabled);
  in.estop = true;
  (void)c.update(from_ms(20), in);
  EXPECT_EQ(c.state(), SafetyState::kSafeStop);
}

// Soft stops: decelerate (hold) while the drives stay enabled, and end by themselves.
TEST(SafetyChain, CommandTimeoutAndStaleSensorDecelerateAndResumeOnTheirOwn) {
  nav::SafetyChain c = enabled_chain();
  nav::SafetyInputs in = healthy();
  in.command_timed_out = true;
  nav::SafetyDecision d = c.update(from_ms(100), in);
  EXPECT_EQ(c.state(), SafetyState::kEnabled);
  EXPECT_EQ(d.request, DriveRequest::kEnable);
  EXPECT_TRUE(d.hold);
  EXPECT_EQ(d.cause, StopCause::kCommandTimeout);
  EXPECT_TRUE(c.changed());
  EXPECT_EQ(c.stops(StopCause::kCommandTimeout), 1U);
  d = c.update(from_ms(120), in);
  EXPECT_FALSE(c.changed());  // one stop, not one per cycle
  EXPECT_EQ(c.stops(StopCause::kCommandTimeout), 1U);
  in.command_timed_out = false;
  d = c.update(from_ms(140), in);
  EXPECT_FALSE(d.hold);
  EXPECT_TRUE(c.changed());
  EXPECT_EQ(c.last().cause, StopCause::kNone);
  in.sensor_stale = true;
  d = c.update(from_ms(160), in);
  EXPECT_TRUE(d.hold);
  EXPECT_EQ(d.cause, StopCause::kSensorStale);
  // A latched cause during a soft stop takes over, and is what the transition names.
  in.drive_fault = true;
  d = c.update(from_ms(180), in);
  EXPECT_EQ(c.state(), SafetyState::kSafeStop);
  EXPECT_EQ(d.request, DriveRequest::kQuickStop);
  EXPECT_EQ(d.cause, StopCause::kDriveFault);
  EXPECT_EQ(c.last().to, SafetyState::kSafeStop);
  EXPECT_EQ(c.last().cause, StopCause::kDriveFault);
  EXPECT_EQ(c.soft_cause(), StopCause::kNone);
}

// ---------------------------------------------------------------------------------------------
// ODrive CANSimple

TEST(OdriveCanSimple, FramesMatchTheProtocolByteForByte) {
  // The documented example: node 1, set_input_vel(-2.5 turns/s, torque 0.25) -> 0x02D.
  const hal::CanFrame f = hal::odrive::set_input_vel(1, -2.5F, 0.25F);
  EXPECT_EQ(f.id, 0x02DU);
  ASSERT_EQ(f.dlc, 8);
  const std::uint8_t want[8] = {0x00, 0x00, 0x20, 0xc0, 0x00, 0x00, 0x80, 0x3e};
  for (int i = 0; i < 8; ++i) EXPECT_EQ(f.data[i], want[i]) << i;
  const hal::CanFrame s =
      hal::odrive::set_axis_state(3, hal::odrive::AxisState::kClosedLoopControl);
  EXPECT_EQ(s.id, (3U << 5) | 0x07U);
  EXPECT_EQ(s.dlc, 4);
  EXPECT_EQ(s.data[0], 8);
  EXPECT_EQ(hal::odrive::clear_errors(3).id, (3U << 5) | 0x18U);
}

struct OdriveRobot {
  core::Arena arena{"t"};
  hal::sim::SimClock clock;
  hal::sim::SimCanNetwork net{clock};
  hal::sim::SimCanBus* host = net.attach(arena, 512);
  hal::sim::SimOdriveAxis axes[2];
  hal::odrive::OdriveMaster master;
  static constexpr double kTurnsPerRad = 20.0 / (2 * M_PI);
  bool master_runs = true;
  OdriveRobot() {
    hal::odrive::AxisSpec specs[2];
    for (int i = 0; i < 2; ++i) {
      hal::sim::SimOdriveConfig c;
      c.node_id = static_cast<std::uint8_t>(i);
      axes[i].attach(c, net.attach(arena, 256));
      axes[i].power_on(0);
      specs[i] = {c.node_id, kTurnsPerRad, i == 0 ? 1 : -1};
    }
    EXPECT_TRUE(master.init(*host, specs, hal::odrive::OdriveConfig{}).is_ok());
  }
  void run(int ms, double wheel, DriveRequest req) {
    const double t[2] = {wheel, wheel};
    for (int i = 0; i < ms; ++i) {
      clock.advance(from_ms(1));
      for (auto& a : axes) a.step(clock.now(), 0.001, true);
      if (master_runs && clock.now() % from_ms(20) == 0) {
        master.command(t, req);
        master.update(clock.now());
      }
    }
  }
};

TEST(OdriveMaster, ComesUpFollowsTargetsAndStops) {
  OdriveRobot r;
  r.run(1000, 0.0, DriveRequest::kDisable);
  EXPECT_TRUE(r.master.all_ready(r.clock.now(), false));
  EXPECT_EQ(r.axes[0].state(), hal::odrive::AxisState::kIdle);
  r.run(1500, 2.0, DriveRequest::kEnable);
  ASSERT_TRUE(r.master.all_ready(r.clock.now(), true));
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(r.axes[i].state(), hal::odrive::AxisState::kClosedLoopControl);
    EXPECT_NEAR(r.master.axis(i).velocity, 2.0, 0.05) << i;
    // Mirrored motor on the right: the axis turns the other way.
    EXPECT_NEAR(r.axes[i].velocity(), (i == 0 ? 1 : -1) * 2.0 * OdriveRobot::kTurnsPerRad, 0.1);
  }
  const double p0 = r.master.axis(0).position;
  r.run(1000, 2.0, DriveRequest::kEnable);
  EXPECT_NEAR(r.master.axis(0).position - p0, 2.0, 0.05);
  // Quick stop: zero set point with the loop closed (braking), then idle when disabled.
  r.run(600, 2.0, DriveRequest::kQuickStop);
  EXPECT_EQ(r.axes[0].state(), hal::odrive::AxisState::kClosedLoopControl);
  EXPECT_LT(std::fabs(r.axes[0].velocity()), 0.05);
  EXPECT_EQ(r.master.counters().quick_stops, 1U);
  r.run(600, 2.0, DriveRequest::kDisable);
  EXPECT_EQ(r.axes[0].state(), hal::odrive::AxisState::kIdle);
  EXPECT_FALSE(r.master.axis(0).enabled);
}

TEST(OdriveMaster, HeartbeatSilenceIsALossAndTheAxisIsConfiguredAgain) {
  OdriveRobot r;
  r.run(1500, 1.0, DriveRequest::kEnable);
  ASSERT_TRUE(r.master.all_ready(r.clock.now(), true));
  r.axes[1].set_heartbeat_silenced(true);
  r.run(500, 1.0, DriveRequest::kEnable);
  EXPECT_EQ(r.master.axis(1).phase, hal::AxisPhase::kLost);
  EXPECT_EQ(r.master.counters().heartbeat_losses, 1U);
  r.axes[1].set_heartbeat_silenced(false);
  r.run(1500, 1.0, DriveRequest::kEnable);
  EXPECT_TRUE(r.master.all_ready(r.clock.now(), true));
}

// Strider hangs: the axis' watchdog drops it to idle with an error; when Strider comes back
// that is a fault (it stopped holding its wheel), latched until the drive layer disables.
TEST(OdriveMaster, WatchdogIdleIsAFaultClearedOnlyAfterADisable) {
  OdriveRobot r;
  r.run(1500, 1.0, DriveRequest::kEnable);
  ASSERT_TRUE(r.master.all_ready(r.clock.now(), true));
  r.master_runs = false;
  r.run(700, 1.0, DriveRequest::kEnable);
  EXPECT_EQ(r.axes[0].state(), hal::odrive::AxisState::kIdle);
  EXPECT_NE(r.axes[0].error() & hal::odrive::kErrorWatchdogTimerExpired, 0U);
  r.master_runs = true;
  r.run(200, 1.0, DriveRequest::kEnable);
  EXPECT_EQ(r.master.axis(0).phase, hal::AxisPhase::kFault);
  r.run(1000, 1.0, DriveRequest::kEnable);
  EXPECT_EQ(r.master.axis(0).phase, hal::AxisPhase::kFault);  // still latched
  r.run(1500, 0.0, DriveRequest::kDisable);
  EXPECT_EQ(r.axes[0].error(), 0U);
  EXPECT_EQ(r.master.axis(0).phase, hal::AxisPhase::kOperational);
  EXPECT_GE(r.master.counters().clear_errors, 1U);
  r.run(1000, 1.0, DriveRequest::kEnable);
  EXPECT_TRUE(r.master.all_ready(r.clock.now(), true));
}

TEST(OdriveMaster, NanEstimatesAndShortFramesAreCountedAndIgnored) {
  OdriveRobot r;
  r.run(1500, 1.0, DriveRequest::kEnable);
  hal::sim::SimCanBus* rogue = r.net.attach(r.arena, 16);
  hal::CanFrame f;
  f.id = hal::odrive::frame_id(0, hal::odrive::kEncoderEstimates);
  f.dlc = 8;
  hal::odrive::put_f32(f.data, std::numeric_limits<float>::quiet_NaN());
  ASSERT_TRUE(rogue->send(f).is_ok());
  f.dlc = 4;
  ASSERT_TRUE(rogue->send(f).is_ok());
  f = hal::CanFrame{};
  f.id = hal::odrive::frame_id(9, hal::odrive::kHeartbeat);  // an axis nobody drives
  f.dlc = 8;
  ASSERT_TRUE(rogue->send(f).is_ok());
  const std::uint64_t malformed = r.master.counters().malformed;
  r.run(40, 1.0, DriveRequest::kEnable);
  EXPECT_EQ(r.master.counters().malformed, malformed + 2);
  EXPECT_GE(r.master.counters().unexpected, 1U);
  EXPECT_TRUE(std::isfinite(r.master.axis(0).position));
  EXPECT_TRUE(r.master.all_ready(r.clock.now(), true));
}

TEST(OdriveMaster, ReleaseLeavesEveryAxisIdle) {
  OdriveRobot r;
  r.run(1500, 1.0, DriveRequest::kEnable);
  ASSERT_EQ(r.axes[0].state(), hal::odrive::AxisState::kClosedLoopControl);
  r.master.release();
  r.master_runs = false;
  r.run(50, 1.0, DriveRequest::kEnable);
  for (const auto& a : r.axes) EXPECT_EQ(a.state(), hal::odrive::AxisState::kIdle);
}

TEST(OdriveMaster, EmergencyStopSendsAZeroSetPointToEveryAxis) {
  OdriveRobot r;
  r.run(1500, 1.0, DriveRequest::kEnable);
  hal::sim::SimCanBus* tap = r.net.attach(r.arena, 16);
  r.master.emergency_stop();
  std::vector<hal::CanFrame> seen;
  hal::CanFrame f;
  while (tap->receive(f).is_ok()) seen.push_back(f);
  ASSERT_EQ(seen.size(), 2U);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(seen[i].id, hal::odrive::frame_id(static_cast<std::uint8_t>(i), 0x0D));
    EXPECT_EQ(hal::odrive::get_f32(seen[i].data), 0.0F);
  }
}

// ---------------------------------------------------------------------------------------------
// Linux backends: what can be checked without the kernel devices (the target test bed runs
// them against a real kernel).

TEST(SocketCan, ErrorFramesDecodeIntoTheBusState) {
  using hal::CanBusState;
  namespace lb = hal::linux_backend;
  std::uint8_t data[8] = {};
  // Controller problem: TX passive (data[1] 0x20), counters given (CAN_ERR_CNT).
  data[1] = 0x20;
  data[6] = 130;
  data[7] = 12;
  lb::CanErrorReport r = lb::decode_error_frame(0x004 | 0x200, data);
  EXPECT_TRUE(r.passive);
  EXPECT_FALSE(r.warning);
  ASSERT_TRUE(r.has_counters);
  EXPECT_EQ(r.tx_errors, 130);
  EXPECT_EQ(r.rx_errors, 12);
  EXPECT_EQ(lb::next_bus_state(CanBusState::kErrorActive, r), CanBusState::kErrorPassive);
  data[1] = 0x08;  // TX warning
  r = lb::decode_error_frame(0x004, data);
  EXPECT_TRUE(r.warning);
  EXPECT_EQ(lb::next_bus_state(CanBusState::kErrorActive, r), CanBusState::kErrorWarning);
  std::memset(data, 0, sizeof data);
  r = lb::decode_error_frame(0x040, data);  // bus-off
  EXPECT_TRUE(r.bus_off);
  EXPECT_EQ(lb::next_bus_state(CanBusState::kErrorPassive, r), CanBusState::kBusOff);
  // Only a restart leaves bus-off; a warning on the way does not.
  data[1] = 0x04;
  EXPECT_EQ(lb::next_bus_state(CanBusState::kBusOff, lb::decode_error_frame(0x004, data)),
            CanBusState::kBusOff);
  r = lb::decode_error_frame(0x100, data);  // restarted
  EXPECT_TRUE(r.restarted);
  EXPECT_EQ(lb::next_bus_state(CanBusState::kBusOff, r), CanBusState::kErrorActive);
  data[1] = 0x40;  // back to error active
  EXPECT_EQ(lb::next_bus_state(CanBusState::kErrorPassive, lb::decode_error_frame(0x004, data)),
            CanBusState::kErrorActive);
  std::memset(data, 0, sizeof data);
  r = lb::decode_error_frame(0x002 | 0x020 | 0x080, data);
  EXPECT_TRUE(r.lost_arbitration);
  EXPECT_TRUE(r.no_ack);
  EXPECT_TRUE(r.bus_error);
}

// Without the interface (or without SocketCAN at all, as on the development machines) open
// fails with a message saying which, and nothing is started.
TEST(SocketCan, OpeningAMissingInterfaceFailsWithTheReason) {
  core::Arena arena("t");
  hal::linux_backend::SocketCanBus bus;
  hal::linux_backend::SocketCanConfig cfg;
  cfg.interface_name = "nocan7";
  const core::Status s = bus.open(arena, cfg);
  ASSERT_FALSE(s.is_ok());
  const std::string why = s.message();
  EXPECT_TRUE(why == "no such CAN interface" ||
              why == "this kernel has no SocketCAN (modules can, can-raw)")
      << why;
  EXPECT_EQ(bus.state(), hal::CanBusState::kDown);
  hal::CanFrame f;
  EXPECT_EQ(bus.send(f).code(), core::StatusCode::kNotConnected);
  cfg.interface_name = "an-interface-name-too-long";
  EXPECT_EQ(bus.open(arena, cfg).code(), core::StatusCode::kInvalidArgument);
}

TEST(Gpiod, AMissingChipIsAClearErrorAndReadsFailSafe) {
  core::Arena arena("t");
  hal::linux_backend::GpiodInput in;
  hal::linux_backend::GpiodLineConfig cfg;
  cfg.chip = "no-such-gpio-chip";
  const core::Status s = in.open(arena, cfg, from_ms(20), 16);
  ASSERT_FALSE(s.is_ok());
  EXPECT_STREQ(s.message(), "GPIO chip not found");
  bool active = false;
  EXPECT_FALSE(in.read_level(active).is_ok());  // the e-stop logic reads this as pressed
  hal::linux_backend::GpiodOutput out;
  EXPECT_FALSE(out.open(cfg, false).is_ok());
  EXPECT_FALSE(out.write(true).is_ok());
}

}  // namespace
}  // namespace strider
