// The simulated robot's physics with the real drive code on top: CANopen master -> CiA 402 sim
// drives -> skid-steer body motion, collisions against ground truth, odometry errors, and the
// safe-torque-off line.
#include <gtest/gtest.h>

#include <cmath>

#include "strider/hal/canopen/cia402_master.hpp"
#include "strider/hal/sim/sim_can.hpp"
#include "strider/hal/sim/sim_clock.hpp"
#include "strider/hal/sim/sim_gpio.hpp"
#include "strider/hal/sim/sim_plant.hpp"
#include "strider/nav/skid_steer.hpp"

namespace strider::hal::sim {
namespace {

constexpr double kCountsPerRad = 38.3 * 2000 / (2 * M_PI);

struct Robot {
  core::Arena arena{"t"};
  SimClock clock;
  SimCanNetwork net{clock};
  SimCanBus* host = net.attach(arena, 512);
  SimWorld world;
  SimBody body;
  SimGpioOutput enable;
  SimPlant plant;
  canopen::Cia402Master master;
  nav::SkidSteer kin{0.11, 0.6, 7.0};

  explicit Robot(const OdometryErrors& odo = {}) {
    WorldSpec s;
    s.walls = {{{-5, -3}, {5, -3}, 2.5, 0.1},
               {{5, -3}, {5, 3}, 2.5, 0.1},
               {{5, 3}, {-5, 3}, 2.5, 0.1},
               {{-5, 3}, {-5, -3}, 2.5, 0.1}};
    EXPECT_TRUE(world.init(arena, s));
    body.set_pose({0, 0, 0});
    PlantWheel wheels[4];
    canopen::DriveSpec specs[4];
    for (int i = 0; i < 4; ++i) {
      const bool left = i < 2;
      wheels[i].drive.node_id = static_cast<std::uint8_t>(i + 1);
      wheels[i].counts_per_rad = kCountsPerRad;
      wheels[i].direction = left ? 1 : -1;
      wheels[i].left = left;
      specs[i] = {static_cast<std::uint8_t>(i + 1), kCountsPerRad, left ? 1 : -1};
    }
    PlantConfig pc;
    pc.wheel_radius = 0.11;
    pc.effective_track = 0.6;
    pc.half_length = 0.315;
    pc.half_width = 0.25;
    pc.odometry = odo;
    EXPECT_TRUE(plant.init(arena, pc, wheels, 4, world, body, net, 64, enable));
    EXPECT_TRUE(master.init(*host, specs, canopen::MasterConfig{}).is_ok());
    clock.set_stepper(&plant, core::from_ms(1));
    EXPECT_TRUE(enable.write(true).is_ok());
  }
  void drive(double seconds, const nav::VelocityCommand& cmd) {
    const nav::SkidSteer::Wheels w = kin.inverse(cmd);
    const double t[4] = {w.left, w.left, w.right, w.right};
    const int cycles = static_cast<int>(std::lround(seconds / 0.02));
    for (int i = 0; i < cycles; ++i) {
      clock.advance(core::from_ms(20));
      master.command(t, hal::DriveRequest::kEnable);
      master.update(clock.now());
    }
  }
};

TEST(SimPlant, DrivesStraightIntoAWallAndStopsThere) {
  Robot r;
  r.drive(1.5, {});  // the drives come up
  ASSERT_TRUE(r.master.all_operational(r.clock.now()));
  r.drive(5.0, {0.3, 0.0});
  const BodyState mid = r.body.state();
  EXPECT_NEAR(mid.speed, 0.3, 0.01);
  EXPECT_NEAR(mid.pose.y, 0.0, 1e-9);
  EXPECT_NEAR(r.plant.distance(), mid.pose.x, 1e-6);
  EXPECT_EQ(r.plant.collisions(), 0U);
  r.drive(20.0, {0.3, 0.0});
  // The front of the 0.63 m footprint meets the x = 5 wall's face (4.95): it stops there.
  const BodyState end = r.body.state();
  EXPECT_NEAR(end.pose.x, 4.95 - 0.315, 0.01);
  EXPECT_EQ(end.speed, 0.0);
  EXPECT_EQ(r.plant.collisions(), 1U);  // one contact, however long it is held
  ASSERT_EQ(r.plant.collision_events().size(), 1U);
  EXPECT_EQ(r.plant.collision_events()[0].kind, Surface::kWall);
  EXPECT_EQ(r.plant.collision_events()[0].item, 1);  // walls[1], the x = 5 wall
  // A true pose at least every 0.2 m travelled.
  const auto& t = r.plant.trajectory();
  ASSERT_GE(t.size(), 20U);
  for (std::size_t i = 1; i < t.size(); ++i) {
    EXPECT_LE(std::hypot(t[i].pose.x - t[i - 1].pose.x, t[i].pose.y - t[i - 1].pose.y), 0.21);
  }
}

TEST(SimPlant, TurnsAboutTheEffectiveTrackAndOdometryDrifts) {
  OdometryErrors odo;
  odo.scale_error = 0.1;
  Robot r(odo);
  r.drive(1.5, {});
  // The wheels' true radius is the configured one over 1.1: commanded on the encoders, the
  // body turns (and rolls) 1.1 times slower than the wheels say.
  r.drive(4.0, {0.0, 0.5});  // in place at 0.5 rad/s by the encoders
  EXPECT_NEAR(r.body.state().yaw_rate, 0.5 / 1.1, 0.01);
  EXPECT_NEAR(r.body.pose().x, 0.0, 1e-6);
  const double yaw0 = r.body.pose().yaw;
  r.drive(2.0, {0.0, 0.5});
  EXPECT_NEAR(std::remainder(r.body.pose().yaw - yaw0, 2 * M_PI), 1.0 / 1.1, 0.02);
  // Straight: the estimate runs 10 % long.
  r.drive(0.5, {});
  const core::Pose2 p0 = r.body.pose();
  PoseEstimate e0;
  ASSERT_TRUE(r.plant.pose_source().read(e0).is_ok());
  r.drive(4.0, {0.2, 0.0});
  r.drive(1.0, {});
  PoseEstimate e1;
  ASSERT_TRUE(r.plant.pose_source().read(e1).is_ok());
  const double truth = std::hypot(r.body.pose().x - p0.x, r.body.pose().y - p0.y);
  const double est = std::hypot(e1.pose.x - e0.pose.x, e1.pose.y - e0.pose.y);
  EXPECT_GT(truth, 0.7);
  EXPECT_NEAR(est, 1.1 * truth, 0.01);
  // A pose jump shows in the estimate only.
  r.plant.jump_estimate(0.5, 0.0, 0.0);
  r.drive(0.1, {});
  PoseEstimate e2;
  ASSERT_TRUE(r.plant.pose_source().read(e2).is_ok());
  EXPECT_NEAR(e2.pose.x - e1.pose.x, 0.5, 1e-6);
}

TEST(SimPlant, MotorEnableLowStopsTheRobot) {
  Robot r;
  r.drive(1.5, {});
  r.drive(3.0, {0.3, 0.0});
  ASSERT_GT(r.body.state().speed, 0.25);
  ASSERT_TRUE(r.enable.write(false).is_ok());  // e-stop: safe torque off, whatever CAN says
  r.drive(1.0, {0.3, 0.0});
  EXPECT_LT(std::fabs(r.body.state().speed), 0.01);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(static_cast<hal::sim::SimCia402Drive&>(r.plant.drive(i)).power_state(),
              canopen::PowerState::kSwitchOnDisabled);
  }
}

}  // namespace
}  // namespace strider::hal::sim
