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

// A closed 10 x 6 m room: wall centre lines at x = +-5, y = +-3, 0.1 m thick (faces 5 cm
// inside), 2.5 m high, no ceiling unless asked.
WorldSpec room_spec(double ceiling = -1.0) {
  WorldSpec s;
  s.name = "room";
  s.ceiling = ceiling;
  s.walls = {{{-5, -3}, {5, -3}, 2.5, 0.1},
             {{5, -3}, {5, 3}, 2.5, 0.1},
             {{5, 3}, {-5, 3}, 2.5, 0.1},
             {{-5, 3}, {-5, -3}, 2.5, 0.1}};
  return s;
}

void make_room(core::Arena& arena, SimWorld& w, double ceiling = -1.0) {
  ASSERT_TRUE(w.init(arena, room_spec(ceiling)));
}

struct Caster {
  core::Arena arena{"cast"};
  SimWorld w;
  CastScratch scratch;
  explicit Caster(const WorldSpec& s) {
    EXPECT_TRUE(w.init(arena, s));
    EXPECT_TRUE(scratch.init(arena, w.solid_count(), 64));
  }
  double range(const core::Vec3& o, const core::Vec3& d, double max = 100.0) {
    const double n = d.norm();
    return w.cast(o, d * (1.0 / n), max, scratch).range;
  }
  Hit hit(const core::Vec3& o, const core::Vec3& d, double max = 100.0) {
    const double n = d.norm();
    return w.cast(o, d * (1.0 / n), max, scratch);
  }
};

TEST(SimWorld, RayHitsWallFaceAtAnalyticDistance) {
  Caster c(room_spec());
  EXPECT_NEAR(c.range({0, 0, 1}, {1, 0, 0}), 4.95, 1e-9);
  EXPECT_NEAR(c.range({1, 0, 1}, {-1, 0, 0}), 5.95, 1e-9);
  EXPECT_NEAR(c.range({0, 0, 1}, {1, 1, 0}), 2.95 * std::sqrt(2.0), 1e-9);  // hits y = 2.95
  const Hit h = c.hit({0, 0, 1}, {1, 0, 0});
  EXPECT_EQ(h.kind, Surface::kWall);
  EXPECT_NEAR(h.normal.x, -1.0, 1e-12);  // faces the ray
  // Downward ray hits the floor; an upward one leaves over the 2.5 m walls without a ceiling.
  EXPECT_NEAR(c.range({0, 0, 1}, {0, 0, -1}), 1.0, 1e-12);
  EXPECT_EQ(c.hit({0, 0, 1}, {0, 0, -1}).kind, Surface::kFloor);
  EXPECT_LT(c.range({0, 0, 1}, {0, 0, 1}), 0.0);
  // A slanted ray that would meet the face above the wall top passes over it...
  EXPECT_LT(c.range({0, 0, 1}, {4.95, 0, 1.6}), 0.0);
  // ...and one just below the top hits the face at the analytic distance.
  EXPECT_NEAR(c.range({0, 0, 1}, {4.95, 0, 1.4}), std::hypot(4.95, 1.4), 1e-9);
  // Out of range is a miss.
  EXPECT_LT(c.range({0, 0, 1}, {1, 0, 0}, 4.0), 0.0);
  Caster with_ceiling(room_spec(2.0));
  EXPECT_NEAR(with_ceiling.range({0, 0, 1}, {0, 0, 1}), 1.0, 1e-12);
  EXPECT_EQ(with_ceiling.hit({0, 0, 1}, {0, 0, 1}).kind, Surface::kCeiling);
}

TEST(SimWorld, DoorIsAnOpeningBelowItsLintel) {
  WorldSpec s = room_spec();
  s.walls.push_back({{-5, 8}, {5, 8}, 2.5, 0.1});  // a wall behind the room
  s.doors.push_back({{2.0, 3.0}, 0.0, 0.9, 2.1});  // in the y = 3 wall
  Caster c(s);
  // Through the opening at 1 m height: on to the wall behind (face at y = 7.95).
  EXPECT_NEAR(c.range({2.0, 0, 1.0}, {0, 1, 0}), 7.95, 1e-9);
  // Above the opening, the lintel: the wall face at y = 2.95.
  const Hit lintel = c.hit({2.0, 0, 2.3}, {0, 1, 0});
  EXPECT_NEAR(lintel.range, 2.95, 1e-9);
  EXPECT_EQ(lintel.kind, Surface::kDoorFrame);
  // Beside the opening (0.5 m off its centre) the wall is whole.
  EXPECT_NEAR(c.range({2.5, 0, 1.0}, {0, 1, 0}), 2.95, 1e-9);
  // A ray rising through the opening hits the lintel's underside at 2.1 m.
  const Hit under = c.hit({2.0, 2.0, 1.0}, {0, 1.0, 1.1});
  EXPECT_EQ(under.kind, Surface::kDoorFrame);
  EXPECT_NEAR(under.normal.z, -1.0, 1e-12);
  EXPECT_NEAR(under.range, std::hypot(1.0, 1.1), 1e-9);
}

TEST(SimWorld, RecessIsAPocketWithABack) {
  WorldSpec s = room_spec();
  // On the x = 5 wall (running +y), opening toward -x (into the room): yaw +pi/2 has its left
  // normal along -x. Deeper (0.2 m) than the wall is thick (0.1 m).
  s.recesses.push_back({{5.0, 0.0}, M_PI / 2, 0.9, 0.2, 2.0});
  Caster c(s);
  const Hit back = c.hit({0, 0, 1.0}, {1, 0, 0});
  EXPECT_NEAR(back.range, 4.95 + 0.2, 1e-9);  // the pocket's back, 0.2 m behind the face
  EXPECT_EQ(back.kind, Surface::kRecess);
  EXPECT_NEAR(c.range({0, 0, 2.2}, {1, 0, 0}), 4.95, 1e-9);    // above it: the wall face
  EXPECT_NEAR(c.range({0, 0.6, 1.0}, {1, 0, 0}), 4.95, 1e-9);  // beside it: the wall face
  // From outside the room the wall is closed where the pocket bulges out.
  EXPECT_NEAR(c.range({7.0, 0, 1.0}, {-1, 0, 0}), 7.0 - (4.95 + 0.2 + 0.05), 1e-9);
}

TEST(SimWorld, StairStepEdges) {
  WorldSpec s = room_spec();
  s.stairs.push_back({{1.0, 0.0}, 0.0, 5, 0.17, 0.28, 1.2});  // rising along +x from x = 1
  Caster c(s);
  // A horizontal ray at 0.1 m meets the first riser, at 0.25 m the second, at 0.4 m the third.
  EXPECT_NEAR(c.range({0, 0, 0.10}, {1, 0, 0}), 1.0, 1e-9);
  EXPECT_NEAR(c.range({0, 0, 0.25}, {1, 0, 0}), 1.28, 1e-9);
  EXPECT_NEAR(c.range({0, 0, 0.40}, {1, 0, 0}), 1.56, 1e-9);
  EXPECT_EQ(c.hit({0, 0, 0.10}, {1, 0, 0}).kind, Surface::kStair);
  // Straight down onto the second tread: its top at 0.34 m.
  const Hit tread = c.hit({1.4, 0, 1.0}, {0, 0, -1});
  EXPECT_NEAR(tread.range, 1.0 - 0.34, 1e-9);
  EXPECT_NEAR(tread.normal.z, 1.0, 1e-12);
  // A ray falling onto the first tread from the side of the flight (off its width) misses it.
  EXPECT_NEAR(c.range({1.1, 0.7, 1.0}, {0, 0, -1}), 1.0, 1e-9);
  // A descending slanted ray hits the top of the first tread at the analytic point.
  const double h = c.range({0.0, 0, 0.5}, {1.2, 0, -0.33});  // z = 0.17 at x = 1.2
  EXPECT_NEAR(h, std::hypot(1.2, 0.33), 1e-9);
}

TEST(SimWorld, RotatedBoxAndColumnsAgreeWithSingleRays) {
  WorldSpec s = room_spec(2.8);
  s.boxes.push_back({{2.0, 1.0, 0.4}, {0.8, 0.6, 0.8}, 0.5});
  s.stairs.push_back({{-3.0, -1.0}, 1.2, 6, 0.15, 0.3, 1.0});
  Caster c(s);
  // The box's near face: the ray from its centre's side along the box's -x axis.
  const double yaw = 0.5;
  const core::Vec3 o{2.0 - 3.0 * std::cos(yaw), 1.0 - 3.0 * std::sin(yaw), 0.4};
  EXPECT_NEAR(c.range(o, {std::cos(yaw), std::sin(yaw), 0}), 3.0 - 0.4, 1e-9);
  // Whole columns give exactly what single rays give.
  std::vector<double> slopes;
  for (int i = -20; i <= 20; ++i) slopes.push_back(0.08 * i);
  std::vector<Hit> col(slopes.size());
  for (int k = 0; k < 36; ++k) {
    const double a = k * M_PI / 18.0;
    const core::Vec3 org{0.3, -0.4, 1.2};
    c.w.cast_column(org, std::cos(a), std::sin(a), slopes, 30.0, col, c.scratch);
    for (std::size_t i = 0; i < slopes.size(); ++i) {
      const Hit one = c.hit(org, {std::cos(a), std::sin(a), slopes[i]}, 30.0);
      ASSERT_NEAR(col[i].range, one.range, 1e-9) << "azimuth " << k << " ray " << i;
      ASSERT_EQ(col[i].kind, one.kind);
    }
  }
}

TEST(SimWorld, FootprintCollisions) {
  WorldSpec s = room_spec();
  s.boxes.push_back({{2.0, 0.0, 1.5}, {0.5, 0.5, 0.4}, 0.0});  // hanging at 1.3..1.7 m
  s.boxes.push_back({{-2.0, 0.0, 0.3}, {0.5, 0.5, 0.6}, 0.7});
  core::Arena arena("t");
  SimWorld w;
  ASSERT_TRUE(w.init(arena, s));
  EXPECT_FALSE(w.collides({0, 0, 0, 0.3, 0.25}, 0.5));
  EXPECT_TRUE(w.collides({4.7, 0, 0, 0.3, 0.25}, 0.5));    // into the x = 5 wall
  EXPECT_FALSE(w.collides({4.6, 0, 0, 0.3, 0.25}, 0.5));   // 5 cm clear of its face
  EXPECT_TRUE(w.collides({4.6, 0, 0.3, 0.3, 0.25}, 0.5));  // turned, a corner touches
  EXPECT_FALSE(w.collides({2.0, 0, 0, 0.3, 0.25}, 0.5));   // under the hanging box
  std::size_t hit = 99;
  EXPECT_TRUE(w.collides({-1.5, 0.1, 0, 0.3, 0.25}, 0.5, &hit));
  EXPECT_EQ(w.solid(hit).kind, Surface::kBox);
}

TEST(SimWorld, OpeningsMustLieOnAWall) {
  WorldSpec s = room_spec();
  s.doors.push_back({{0.0, 0.0}, 0.0, 0.9, 2.0});  // in the middle of the room
  SpecError e = validate(s);
  EXPECT_EQ(e.key, "doors[0]");
  s.doors[0] = {{0.0, 3.0}, M_PI / 2, 0.9, 2.0};  // on the wall line but across it
  EXPECT_EQ(validate(s).key, "doors[0]");
  s.doors[0] = {{4.8, 3.0}, 0.0, 0.9, 2.0};  // sticks out past the wall's end
  EXPECT_EQ(validate(s).key, "doors[0]");
  s.doors[0] = {{0.0, 3.0}, M_PI, 0.9, 2.0};  // along the wall, either direction
  EXPECT_TRUE(validate(s).ok());
  s.recesses.push_back({{0.5, 3.0}, 0.0, 0.9, 0.1, 2.0});  // overlaps the door
  e = validate(s);
  EXPECT_FALSE(e.ok());
  EXPECT_NE(e.what.find("does not overlap"), std::string::npos) << e.what;
  core::Arena arena("t");
  SimWorld w;
  SpecError why;
  EXPECT_FALSE(w.init(arena, s, &why));
  EXPECT_EQ(why.key, e.key);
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
  ASSERT_TRUE(scanner.init(arena));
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
  // Step 540 looks along +x: the wall face at 4.95 m, within 5 sigma of the 1 cm noise.
  EXPECT_NEAR(ranges[540], 4.95, 0.05);
  // Step 180 looks along -y (angle -pi/2): the wall face at 2.95 m.
  EXPECT_NEAR(ranges[180], 2.95, 0.05);
  // Skipped scans are counted, and the newest one is delivered.
  clock.advance(from_ms(100));
  ASSERT_TRUE(scanner.read_scan(scan).is_ok());
  EXPECT_EQ(scan.stamp, from_ms(100));
  EXPECT_EQ(scanner.skipped_scans(), 3U);
}

TEST(SimLaserScanner, ATurningRobotsScanIsSweptBeamByBeam) {
  // Each beam is cast from where the body was at its own time (a real scanner's skew): at
  // 2 rad/s the last beam of a 1081-step sweep sees the room from 2.2 degrees further round.
  core::Arena arena("t");
  SimWorld w;
  make_room(arena, w);
  SimClock clock;
  SimBody body;
  SimScannerConfig cfg = horizontal_scanner();
  SimLaserScanner swept(cfg, clock, w, body);
  SimLaserScanner still(cfg, clock, w, body);
  ASSERT_TRUE(swept.init(arena) && still.init(arena));
  BodyState b;
  b.pose = {0.5, -0.3, 0.2};
  b.yaw_rate = 2.0;
  b.speed = 0.5;
  const core::TimeNs now = from_ms(25);  // the scan is complete; step 0 was at 0
  std::vector<float> r(cfg.info.steps), ref(cfg.info.steps);
  swept.simulate_sweep(b, now, 0, r.data(), nullptr, false);
  for (std::uint32_t i : {0U, 300U, 540U, 800U, 1080U}) {
    const double dt =
        core::to_seconds(cfg.info.time_increment * static_cast<core::TimeNs>(i) - now);
    const double mid = b.pose.yaw + 0.5 * b.yaw_rate * dt;
    const core::Pose2 at{b.pose.x + b.speed * dt * std::cos(mid),
                         b.pose.y + b.speed * dt * std::sin(mid), b.pose.yaw + b.yaw_rate * dt};
    still.simulate(at, ref.data(), nullptr, false);
    EXPECT_NEAR(r[i], ref[i], 1e-5) << "beam " << i;
  }
  // Not the scan from one pose: the room's walls are hit at other ranges.
  still.simulate(b.pose, ref.data(), nullptr, false);
  int differ = 0;
  for (std::uint32_t i = 0; i < cfg.info.steps; ++i) differ += std::fabs(r[i] - ref[i]) > 0.01F;
  EXPECT_GT(differ, 500);
}

TEST(SimLaserScanner, SameSeedSameNoise) {
  core::Arena arena("t");
  SimWorld w;
  make_room(arena, w);
  SimClock clock;
  SimBody body;
  SimLaserScanner a(horizontal_scanner(), clock, w, body), b(horizontal_scanner(), clock, w, body);
  ASSERT_TRUE(a.init(arena));
  ASSERT_TRUE(b.init(arena));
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
  ASSERT_TRUE(s.init(arena));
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
  ASSERT_TRUE(s.init(arena));
  clock.advance(from_ms(30));
  std::vector<float> r(10);
  LaserScan scan;
  scan.ranges = r;
  EXPECT_EQ(s.read_scan(scan).code(), core::StatusCode::kInvalidArgument);
}

TEST(SimSpinningLidar, OneSweepPerRevolution) {
  core::Arena arena("t");
  SimWorld w;
  make_room(arena, w, 3.0);  // without a ceiling the upper beams leave over the 2.5 m walls
  SimClock clock;
  SimBody body;
  SimSpinningLidarConfig cfg;
  cfg.mount = core::Pose3::from_xyz_rpy(0, 0, 1.4, 0, 0, 0);
  cfg.noise.grazing_deg = 90.0;  // keep every return: the count is the point here
  SimSpinningLidar lidar(cfg, clock, w, body);
  ASSERT_TRUE(lidar.init(arena));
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
    if (pts[i].azimuth_centideg == 0 && std::fabs(pts[i].x - 4.95F) < 0.1F) ++near_wall;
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
  // The pixels beside the centre look at the x = 5 wall face: depth along the optical axis
  // 4950 mm for every pixel on the wall (a plane facing the camera has one depth).
  EXPECT_NEAR(depth[24 * 64 + 32], 4950, 1);
  EXPECT_NEAR(depth[10 * 64 + 5], 4950, 1);
  EXPECT_GT(color[3 * (24 * 64 + 32)], 0);
  // The bottom row sees the floor: depth z with 1 m camera height, row centre v = 47.5.
  const double ray_down = (47.5 - 24.0) / 60.0;  // y_o / z_o
  EXPECT_NEAR(depth[47 * 64 + 32], 1000.0 / ray_down, 2.0);
}

TEST(SimRgbdCamera, StepEdgesShowInDepthAndColour) {
  core::Arena arena("t");
  WorldSpec s = room_spec(2.8);
  s.stairs.push_back({{2.0, -1.0}, 0.0, 6, 0.17, 0.28, 2.0});
  SimWorld w;
  ASSERT_TRUE(w.init(arena, s));
  SimClock clock;
  SimBody body;
  SimRgbdConfig cfg;
  cfg.intrinsics = {160, 120, 150.0F, 150.0F, 80.0F, 60.0F, 0.001F};
  cfg.mount = core::Pose3::from_xyz_rpy(0, 0, 1.4, 0, 0.35, 0);  // looking down at the flight
  cfg.depth_noise_k = 0.0;
  SimRgbdCamera cam(cfg, clock, w, body);
  ASSERT_TRUE(cam.init(arena));
  std::vector<std::uint8_t> color(160 * 120 * 3);
  std::vector<std::uint16_t> depth(160 * 120);
  RgbdFrame f;
  f.color = color;
  f.depth = depth;
  cam.render({0, 0, 0}, f);
  // Down the centre column the brightness alternates between risers and treads: count the
  // steps in grey level, and check depth jumps at riser edges.
  int edges = 0, jumps = 0;
  for (int v = 1; v < 120; ++v) {
    const int a = color[3 * ((v - 1) * 160 + 80) + 1], b = color[3 * (v * 160 + 80) + 1];
    if (std::abs(a - b) > 20) ++edges;
    const int da = depth[(v - 1) * 160 + 80], db = depth[v * 160 + 80];
    if (std::abs(da - db) > 60) ++jumps;
  }
  EXPECT_GE(edges, 6);
  EXPECT_GE(jumps, 3);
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
  // A dropout silences it, and it resumes with fresh samples only.
  imu.faults().set_dropout(true);
  clock.advance(from_ms(100));
  EXPECT_EQ(imu.read(buf, n).code(), core::StatusCode::kNoData);
  imu.faults().set_dropout(false);
  clock.advance(from_ms(10));
  ASSERT_TRUE(imu.read(buf, n).is_ok());
  EXPECT_EQ(n, 2U);
}

TEST(SimLaserScanner, CoronalFanMatchesSingleRaysAndGrazingReturnsAreLost) {
  core::Arena arena("t");
  WorldSpec spec = room_spec(2.8);
  spec.stairs.push_back({{1.0, 1.5}, 0.0, 5, 0.17, 0.28, 1.0});
  SimWorld w;
  ASSERT_TRUE(w.init(arena, spec));
  SimClock clock;
  SimBody body;
  SimScannerConfig cfg = horizontal_scanner();
  cfg.mount = core::Pose3::from_xyz_rpy(0, 0, 1.2, 0, M_PI / 2, 0);  // scan plane across x
  cfg.noise.grazing_deg = 90.0;
  SimLaserScanner coronal(cfg, clock, w, body);
  ASSERT_TRUE(coronal.init(arena));
  EXPECT_TRUE(coronal.vertical_fan());
  std::vector<float> r(1081);
  CastScratch scratch;
  ASSERT_TRUE(scratch.init(arena, w.solid_count(), 4));
  const core::Pose2 pose{1.5, 0.2, 0.3};
  coronal.simulate(pose, r.data(), nullptr, false);
  const core::Pose3 ws = pose.to_pose3().compose(cfg.mount);
  for (std::uint32_t i = 0; i < 1081; i += 7) {
    const double a = cfg.info.angle_min + i * static_cast<double>(cfg.info.angle_increment);
    const Hit h = w.cast(ws.t, ws.rotate({std::cos(a), std::sin(a), 0}), 30.0, scratch);
    ASSERT_NEAR(r[i], h.range, 1e-4) << "ray " << i;
  }
  // Grazing: a horizontal scanner next to a wall loses the returns that meet it at more than
  // 85 degrees from its normal.
  SimScannerConfig hc = horizontal_scanner();
  SimLaserScanner side(hc, clock, w, body);
  ASSERT_TRUE(side.init(arena));
  side.simulate({0.0, 2.8, 0.0}, r.data(), nullptr, false);  // 15 cm from the y = 3 wall face
  const double ahead = 0.05;  // 2.9 degrees off the wall face, met 3 m ahead: grazing
  const auto i_graze =
      static_cast<std::size_t>(std::lround((ahead - hc.info.angle_min) / hc.info.angle_increment));
  EXPECT_TRUE(std::isnan(r[i_graze]));
  EXPECT_NEAR(r[540], 4.95, 1e-6);  // square on to the x = 5 wall
}

TEST(SimSensors, FaultsSilenceOrCorruptTheData) {
  core::Arena arena("t");
  SimWorld w;
  make_room(arena, w);
  SimClock clock;
  SimBody body;
  SimLaserScanner s(horizontal_scanner(), clock, w, body);
  ASSERT_TRUE(s.init(arena));
  std::vector<float> r(1081);
  LaserScan scan;
  scan.ranges = r;
  s.faults().set_dropout(true);
  clock.advance(from_ms(30));
  EXPECT_EQ(s.read_scan(scan).code(), core::StatusCode::kNoData);
  s.faults().set_dropout(false);
  s.faults().set_corrupt(true);
  clock.advance(from_ms(25));
  ASSERT_TRUE(s.read_scan(scan).is_ok());
  int inf = 0, nan = 0;
  for (float v : r) {
    inf += std::isinf(v) ? 1 : 0;
    nan += std::isnan(v) ? 1 : 0;
  }
  EXPECT_GT(inf, 0);
  EXPECT_EQ(inf + nan, 1081);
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
