#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "strider/hal/sim/sim_can.hpp"
#include "strider/hal/sim/sim_clock.hpp"
#include "strider/hal/sim/sim_gpio.hpp"
#include "strider/hal/sim/sim_sensors.hpp"
#include "strider/hal/sim/sim_world.hpp"

namespace strider::hal::sim {
namespace {

using core::from_ms;

// A closed 10 x 6 m room, walls 2.5 m high, no ceiling.
void make_room(core::Arena& arena, SimWorld& w) {
  ASSERT_TRUE(w.init(arena, 4));
  ASSERT_TRUE(w.add_wall({-5, -3, 5, -3, 2.5, 0.1}));
  ASSERT_TRUE(w.add_wall({5, -3, 5, 3, 2.5, 0.1}));
  ASSERT_TRUE(w.add_wall({5, 3, -5, 3, 2.5, 0.1}));
  ASSERT_TRUE(w.add_wall({-5, 3, -5, -3, 2.5, 0.1}));
}

TEST(SimWorld, RayHitsWallAtAnalyticDistance) {
  core::Arena arena("t");
  SimWorld w;
  make_room(arena, w);
  EXPECT_NEAR(w.cast({0, 0, 1}, {1, 0, 0}, 100), 5.0, 1e-12);
  EXPECT_NEAR(w.cast({1, 0, 1}, {-1, 0, 0}, 100), 6.0, 1e-12);
  const double s = 1.0 / std::sqrt(2.0);
  EXPECT_NEAR(w.cast({0, 0, 1}, {s, s, 0}, 100), 3.0 * std::sqrt(2.0), 1e-9);  // hits y = 3
  // Downward ray hits the floor; an upward one leaves over the 2.5 m walls without a ceiling.
  EXPECT_NEAR(w.cast({0, 0, 1}, {0, 0, -1}, 100), 1.0, 1e-12);
  EXPECT_LT(w.cast({0, 0, 1}, {0, 0, 1}, 100), 0.0);
  // A ray that would meet the wall face above its top passes over it.
  const double up = std::atan2(2.0, 5.0);
  EXPECT_LT(w.cast({0, 0, 1}, {std::cos(up), 0, std::sin(up)}, 100), 0.0);
  w.set_ceiling(2.0);
  EXPECT_NEAR(w.cast({0, 0, 1}, {0, 0, 1}, 100), 1.0, 1e-12);
  // Out of range is a miss.
  EXPECT_LT(w.cast({0, 0, 1}, {1, 0, 0}, 4.0), 0.0);
}

SimScannerConfig horizontal_scanner() {
  SimScannerConfig c;
  c.info.steps = 1081;
  c.info.angle_min = static_cast<float>(-0.75 * M_PI);
  c.info.angle_increment = static_cast<float>(1.5 * M_PI / 1080);
  c.info.range_min = 0.023F;
  c.info.range_max = 30.0F;
  c.info.scan_period = 25'000'000;
  c.info.time_increment = c.info.scan_period / 1440;
  c.mount = core::Pose3::from_xyz_rpy(0, 0, 1.0, 0, 0, 0);
  return c;
}

TEST(SimLaserScanner, ScansOnScheduleWithWallRanges) {
  core::Arena arena("t");
  SimWorld w;
  make_room(arena, w);
  SimClock clock;
  SimBody body;
  SimScannerConfig cfg = horizontal_scanner();
  SimLaserScanner scanner(cfg, clock, w, body);
  std::vector<float> ranges(cfg.info.steps), intensities(cfg.info.steps);
  LaserScan scan;
  scan.ranges = ranges;
  scan.intensities = intensities;
  EXPECT_EQ(scanner.read_scan(scan).code(), core::StatusCode::kNoData);  // first scan not done
  clock.advance(from_ms(25));
  ASSERT_TRUE(scanner.read_scan(scan).is_ok());
  EXPECT_EQ(scan.stamp, 0);
  EXPECT_EQ(scan.count, cfg.info.steps);
  EXPECT_EQ(scanner.read_scan(scan).code(), core::StatusCode::kNoData);  // no duplicate
  // Step 540 looks along +x: the wall at 5 m, within 5 sigma of the 1 cm noise.
  EXPECT_NEAR(ranges[540], 5.0, 0.05);
  // Step 180 looks along -y (angle -pi/2): the wall at 3 m.
  EXPECT_NEAR(ranges[180], 3.0, 0.05);
  // Skipped scans are counted, and the newest one is delivered.
  clock.advance(from_ms(100));
  ASSERT_TRUE(scanner.read_scan(scan).is_ok());
  EXPECT_EQ(scan.stamp, from_ms(100));
  EXPECT_EQ(scanner.skipped_scans(), 3U);
}

TEST(SimLaserScanner, SameSeedSameNoise) {
  core::Arena arena("t");
  SimWorld w;
  make_room(arena, w);
  SimClock clock;
  SimBody body;
  SimLaserScanner a(horizontal_scanner(), clock, w, body), b(horizontal_scanner(), clock, w, body);
  clock.advance(from_ms(30));
  std::vector<float> ra(1081), rb(1081);
  LaserScan sa, sb;
  sa.ranges = ra;
  sb.ranges = rb;
  ASSERT_TRUE(a.read_scan(sa).is_ok());
  ASSERT_TRUE(b.read_scan(sb).is_ok());
  EXPECT_EQ(ra, rb);
}

TEST(SimLaserScanner, SwitchedOnLateStartsWithTheCurrentScan) {
  core::Arena arena("t");
  SimWorld w;
  make_room(arena, w);
  SimClock clock(core::from_seconds(1000.0));  // a host clock's uptime
  SimBody body;
  SimLaserScanner s(horizontal_scanner(), clock, w, body);
  std::vector<float> r(1081);
  LaserScan scan;
  scan.ranges = r;
  EXPECT_EQ(s.read_scan(scan).code(), core::StatusCode::kNoData);
  clock.advance(from_ms(25));
  ASSERT_TRUE(s.read_scan(scan).is_ok());
  EXPECT_EQ(scan.stamp, core::from_seconds(1000.0));
  EXPECT_EQ(s.skipped_scans(), 0U);
}

TEST(SimLaserScanner, TooSmallBufferIsRefused) {
  core::Arena arena("t");
  SimWorld w;
  make_room(arena, w);
  SimClock clock;
  SimBody body;
  SimLaserScanner s(horizontal_scanner(), clock, w, body);
  clock.advance(from_ms(30));
  std::vector<float> r(10);
  LaserScan scan;
  scan.ranges = r;
  EXPECT_EQ(s.read_scan(scan).code(), core::StatusCode::kInvalidArgument);
}

TEST(SimSpinningLidar, OneSweepPerRevolution) {
  core::Arena arena("t");
  SimWorld w;
  make_room(arena, w);
  SimClock clock;
  SimBody body;
  w.set_ceiling(3.0);  // without it the upper beams leave over the 2.5 m walls
  SimSpinningLidarConfig cfg;
  cfg.mount = core::Pose3::from_xyz_rpy(0, 0, 1.4, 0, 0, 0);
  SimSpinningLidar lidar(cfg, clock, w, body);
  std::vector<LidarPoint> pts(cfg.max_points_per_batch);
  clock.advance(from_ms(100));
  LidarBatch batch;
  batch.points = pts;
  ASSERT_TRUE(lidar.read(batch).is_ok());
  EXPECT_TRUE(batch.sweep_complete);
  // In a closed room with floor and ceiling every beam hits something.
  EXPECT_EQ(batch.count, 16U * 1800U);
  // Points are in the sensor frame: the horizontal-ish beams ahead end near the x = 5 wall.
  int near_wall = 0;
  for (std::uint32_t i = 0; i < batch.count; ++i) {
    if (pts[i].azimuth_centideg == 0 && std::fabs(pts[i].x - 5.0F) < 0.1F) ++near_wall;
  }
  EXPECT_GT(near_wall, 4);
  EXPECT_EQ(lidar.read(batch).code(), core::StatusCode::kNoData);
}

TEST(SimRgbdCamera, DepthOfAWallAhead) {
  core::Arena arena("t");
  SimWorld w;
  make_room(arena, w);
  SimClock clock;
  SimBody body;
  SimRgbdConfig cfg;
  cfg.intrinsics = {64, 48, 60.0F, 60.0F, 32.0F, 24.0F, 0.001F};
  cfg.mount = core::Pose3::from_xyz_rpy(0, 0, 1.0, 0, 0, 0);
  cfg.depth_noise_k = 0.0;
  SimRgbdCamera cam(cfg, clock, w, body);
  ASSERT_TRUE(cam.init(arena));
  std::vector<std::uint8_t> color(64 * 48 * 3);
  std::vector<std::uint16_t> depth(64 * 48);
  RgbdFrame f;
  f.color = color;
  f.depth = depth;
  clock.advance(from_ms(40));
  ASSERT_TRUE(cam.read_frame(f).is_ok());
  // The centre pixel looks at the x = 5 wall: depth along the optical axis ~5000 mm.
  EXPECT_NEAR(depth[24 * 64 + 32], 5000, 5);
  EXPECT_GT(color[3 * (24 * 64 + 32)], 0);
}

TEST(SimImu, SampleRateAndGravity) {
  SimClock clock;
  SimBody body;
  SimImu imu(SimImuConfig{}, clock, body);
  std::vector<ImuSample> buf(400);
  clock.advance(from_ms(995));
  std::size_t n = 0;
  ASSERT_TRUE(imu.read(buf, n).is_ok());
  EXPECT_EQ(n, 200U);  // 0, 5, ..., 995 ms
  double az = 0;
  for (std::size_t i = 0; i < n; ++i) az += buf[i].accel[2];
  EXPECT_NEAR(az / static_cast<double>(n), 9.80665, 0.01);
  EXPECT_EQ(imu.read(buf, n).code(), core::StatusCode::kNoData);
}

TEST(SimCan, FramesReachOtherEndpointsOnlyAndBusOffRefuses) {
  core::Arena arena("t");
  SimClock clock(from_ms(7));
  SimCanNetwork net(clock);
  SimCanBus* host = net.attach(arena, 4);
  SimCanBus* drive = net.attach(arena, 2);
  ASSERT_NE(host, nullptr);
  ASSERT_NE(drive, nullptr);
  CanFrame f;
  f.id = 0x601;
  f.dlc = 8;
  f.data[0] = 0x40;
  ASSERT_TRUE(host->send(f).is_ok());
  CanFrame got;
  EXPECT_EQ(host->receive(got).code(), core::StatusCode::kNoData);  // no echo to the sender
  ASSERT_TRUE(drive->receive(got).is_ok());
  EXPECT_EQ(got.id, 0x601U);
  EXPECT_EQ(got.data[0], 0x40);
  EXPECT_EQ(got.stamp, from_ms(7));
  EXPECT_EQ(net.frames_delivered(), 1U);
  // A receiver that does not drain loses frames, and counts them.
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(host->send(f).is_ok());
  EXPECT_EQ(drive->counters().rx_overruns, 1U);
  // Bad frames are refused.
  f.dlc = 9;
  EXPECT_EQ(host->send(f).code(), core::StatusCode::kInvalidArgument);
  f.dlc = 1;
  f.id = 0x800;
  EXPECT_EQ(host->send(f).code(), core::StatusCode::kInvalidArgument);
  f.id = 0x80;
  net.set_state(CanBusState::kBusOff);
  EXPECT_EQ(host->state(), CanBusState::kBusOff);
  EXPECT_EQ(host->send(f).code(), core::StatusCode::kUnavailable);
  EXPECT_EQ(host->counters().tx_dropped, 1U);
}

TEST(SimGpio, EdgesAreStampedAndFailureIsReported) {
  core::Arena arena("t");
  SimClock clock;
  SimGpioInput in(clock, false);
  ASSERT_TRUE(in.init(arena, 2));
  clock.advance(from_ms(3));
  in.set(true);
  in.set(true);  // no change, no edge
  clock.advance(from_ms(2));
  in.set(false);
  GpioEdge e;
  ASSERT_TRUE(in.read_edge(e).is_ok());
  EXPECT_TRUE(e.rising);
  EXPECT_EQ(e.stamp, from_ms(3));
  ASSERT_TRUE(in.read_edge(e).is_ok());
  EXPECT_FALSE(e.rising);
  EXPECT_EQ(e.stamp, from_ms(5));
  EXPECT_EQ(in.read_edge(e).code(), core::StatusCode::kNoData);
  // Edges beyond the ring's capacity are lost and counted.
  in.set(true);
  in.set(false);
  in.set(true);
  EXPECT_EQ(in.edges_lost(), 1U);
  in.fail(true);
  bool level = false;
  EXPECT_EQ(in.read_level(level).code(), core::StatusCode::kIoError);

  SimGpioOutput out;
  ASSERT_TRUE(out.write(true).is_ok());
  EXPECT_TRUE(out.last_written());
  out.fail(true);
  EXPECT_FALSE(out.write(false).is_ok());
  EXPECT_TRUE(out.last_written());
}

}  // namespace
}  // namespace strider::hal::sim
