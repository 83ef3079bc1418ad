// Bad configuration stops start-up: one line naming the file, the key path and what was
// expected, and exit code 2, through the same entry point main() uses.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "strider/app/cli.hpp"
#include "strider/app/config.hpp"

namespace strider::app {
namespace {

namespace fs = std::filesystem;

struct CliResult {
  int code;
  std::string out, err;
};

CliResult run_cli(std::initializer_list<const char*> args) {
  std::vector<const char*> argv{"strider"};
  argv.insert(argv.end(), args.begin(), args.end());
  char *out_buf = nullptr, *err_buf = nullptr;
  std::size_t out_len = 0, err_len = 0;
  std::FILE* out = open_memstream(&out_buf, &out_len);
  std::FILE* err = open_memstream(&err_buf, &err_len);
  const int code = cli_main(static_cast<int>(argv.size()), argv.data(), out, err);
  std::fclose(out);
  std::fclose(err);
  CliResult r{code, std::string(out_buf, out_len), std::string(err_buf, err_len)};
  std::free(out_buf);
  std::free(err_buf);
  return r;
}

// A private copy of config/ per test, edited by the case.
class ConfigCopy {
 public:
  ConfigCopy() {
    char tmpl[] = "/tmp/strider_config_XXXXXX";
    dir_ = mkdtemp(tmpl);
    fs::copy(fs::path(STRIDER_SOURCE_DIR) / "config", dir_ / "config", fs::copy_options::recursive);
  }
  ~ConfigCopy() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  [[nodiscard]] std::string path(const std::string& rel) const {
    return (dir_ / "config" / rel).string();
  }
  [[nodiscard]] std::string mission() const { return path("missions/office.yaml"); }

  // Replaces the first occurrence of `from` in the file (the test fails if it is absent).
  void edit(const std::string& rel, const std::string& from, const std::string& to) const {
    std::ifstream in(path(rel));
    std::stringstream ss;
    ss << in.rdbuf();
    std::string text = ss.str();
    const auto pos = text.find(from);
    ASSERT_NE(pos, std::string::npos) << "'" << from << "' not in " << rel;
    text.replace(pos, from.size(), to);
    std::ofstream(path(rel)) << text;
  }

 private:
  fs::path dir_;
};

struct BadCase {
  const char* name;
  const char* file;  // under config/
  const char* from;
  const char* to;
  const char* message;  // expected after "<file>: "
};

void PrintTo(const BadCase& c, std::ostream* os) {
  *os << c.name;
}

class BadConfig : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadConfig, StopsStartUpWithOneLineAndExitCode2) {
  const BadCase& c = GetParam();
  ConfigCopy cfg;
  cfg.edit(c.file, c.from, c.to);
  const std::string mission = cfg.mission();
  const std::string out = cfg.path("../out");
  const CliResult r = run_cli({"run", "--config", mission.c_str(), "--out", out.c_str()});
  EXPECT_EQ(r.code, 2) << r.err;
  // Exactly one line.
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
  // Names the file (the edited one, or the mission for a reference to a missing file).
  EXPECT_NE(r.err.find(c.message), std::string::npos)
      << "expected '" << c.message << "' in: " << r.err;
  // Nothing started: no report.
  EXPECT_FALSE(fs::exists(fs::path(out) / "report.json"));
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BadConfig,
    ::testing::Values(
        BadCase{"LinuxScannerWithoutLink", "robot/p3at_sim.yaml",
                "      backend: sim\n      device: /dev/serial/by-id/"
                "usb-Hokuyo_Data_Flex_for_USB_URG-Series_USB_Driver-if00",
                "      backend: linux",
                "p3at_sim.yaml: robot.sensors.coronal_lidar.backend: linux needs exactly one of "
                "device (a tty), tcp or usb"},
        BadCase{"ScannerUsbIdMalformed", "robot/p3at_sim.yaml",
                "    horizontal_lidar:           # Hokuyo UTM-30LX at the front, horizontal\n"
                "      backend: sim",
                "    horizontal_lidar:\n      backend: sim\n      usb: 15d1",
                "p3at_sim.yaml: robot.sensors.horizontal_lidar.usb: expected VID:PID[:SERIAL] in "
                "hex (15d1:0000), got '15d1'"},
        BadCase{"ImuLinuxWithoutLink", "robot/p3at_sim.yaml", "    imu:\n      backend: sim",
                "    imu:\n      backend: linux",
                "p3at_sim.yaml: robot.sensors.imu.backend: linux needs exactly one of device (a "
                "tty) or udp_port"},
        BadCase{"RgbdColourFormat", "robot/p3at_sim.yaml", "      range_max: 10.0\n",
                "      range_max: 10.0\n      color_format: RGB3\n",
                "p3at_sim.yaml: robot.sensors.rgbd.color_format: expected one of"},
        BadCase{"RealDeviceInASimulatedMission", "robot/p3at_sim.yaml",
                "      backend: sim\n      device: /dev/serial/by-id/",
                "      backend: linux\n      device: /dev/serial/by-id/",
                "p3at_sim.yaml: sensors.coronal_lidar: backend linux reads the real device; a "
                "simulated mission runs sim or wire"},
        BadCase{"UnknownKey", "default.yaml", "  alpha: 0.75", "  alpah: 0.75\n  alpha: 0.75",
                "default.yaml: perception.alpah: unknown key (expected one of: alpha,"},
        BadCase{
            "MissingKey", "default.yaml", "  chunk_overlap: 2.0", "",
            "default.yaml: perception.chunk_overlap: missing key (expected a number in [0.1, 50])"},
        BadCase{"WrongType", "default.yaml", "  alpha: 0.75", "  alpha: high",
                "default.yaml: perception.alpha: expected a number in [0.5, 0.99], got 'high'"},
        BadCase{"OutOfRange", "default.yaml", "  alpha: 0.75", "  alpha: 1.5",
                "default.yaml: perception.alpha: expected a number in [0.5, 0.99], got 1.5"},
        BadCase{"VoxelDoesNotDivide", "default.yaml", "    voxel: 0.1", "    voxel: 0.3",
                "default.yaml: perception.rolling_grid.voxel: expected a voxel size that divides "
                "the extent on axis 0 (8 m)"},
        BadCase{"ChunkMoveBeyondAlpha", "default.yaml", "  chunk_overlap: 2.0",
                "  chunk_overlap: 3.0",
                "default.yaml: perception.chunk_overlap: expected at most (1 - alpha) x the "
                "rolling grid's x size (2 m)"},
        BadCase{"RadiiOutOfOrder", "default.yaml", "radii: [0.15, 0.25, 0.40]",
                "radii: [0.25, 0.15, 0.40]",
                "default.yaml: perception.planes.radii: expected radii in increasing order"},
        BadCase{"DoorWallAboveGrid", "default.yaml", "      wall_height: 1.4",
                "      wall_height: 2.0",
                "default.yaml: perception.structures.doors.wall_height: expected a height inside "
                "the rolling grid (-0.05 to 1.45 m)"},
        BadCase{"RiseRangeReversed", "default.yaml", "      rise: [0.13, 0.22]",
                "      rise: [0.22, 0.13]",
                "default.yaml: perception.structures.stairs.rise: expected [min, max] with min <= "
                "max"},
        BadCase{"OpenStepsAboveSteps", "default.yaml", "      min_steps_open: 4",
                "      min_steps_open: 6",
                "default.yaml: perception.structures.stairs.min_steps_open: expected an integer "
                "in [3, 5], got 6"},
        BadCase{"StaticGridTooFine", "default.yaml", "    voxel: 0.5", "    voxel: 0.01",
                "default.yaml: perception.static_grid.voxel: expected at most 5e+07 cells"},
        BadCase{"MotionGateNegative", "default.yaml", "scanner:        {translation: 0.005",
                "scanner:        {translation: -1",
                "default.yaml: perception.min_motion.scanner.translation: expected a number in "
                "[0, 10], got -1"},
        BadCase{"IntegerExpected", "default.yaml", "base_tick_us: 5000", "base_tick_us: 5000.5",
                "default.yaml: scheduler.base_tick_us: expected an integer in [100, 1000000], got "
                "'5000.5'"},
        BadCase{"MissingGroup", "default.yaml",
                "    slow:       {priority: 40, cpu: -1}     # 10 Hz: health", "",
                "default.yaml: scheduler.groups.slow: missing key (expected a mapping)"},
        BadCase{"BaseTickBreaksTable", "default.yaml", "base_tick_us: 5000", "base_tick_us: 3000",
                "default.yaml: scheduler.base_tick_us: expected a divisor of every rate-group "
                "period (fast 5000, control 20000, perception 25000, slow 100000, planning 100000, "
                "vision 30000, localization 25000 us), "
                "got 3000"},
        BadCase{"LocalizationSource", "default.yaml", "    source: slam ", "    source: gps ",
                "default.yaml: perception.localization.source: expected one of: slam, odometry, "
                "simulator, got 'gps'"},
        BadCase{"UnknownBackend", "robot/p3at_sim.yaml",
                "      backend: sim\n      device: /dev/serial",
                "      backend: hokuyo\n      device: /dev/serial",
                "p3at_sim.yaml: robot.sensors.coronal_lidar.backend: expected one of: sim, wire, "
                "linux, got 'hokuyo'"},
        BadCase{
            "CameraHasNoWireBackend", "robot/p3at_sim.yaml",
            "    rgbd:                       # D435-like colour + depth camera looking forward\n"
            "      backend: sim",
            "    rgbd:                       # D435-like colour + depth camera looking forward\n"
            "      backend: wire",
            "p3at_sim.yaml: robot.sensors.rgbd.backend: expected one of: sim, linux, got 'wire'"},
        BadCase{"NodeIdRange", "robot/p3at_sim.yaml", "right: [3, 4]", "right: [3, 300]",
                "p3at_sim.yaml: robot.drives.right[1]: expected a CANopen node id in [1, 127], "
                "got '300'"},
        BadCase{"NodeIdTwice", "robot/p3at_sim.yaml", "right: [3, 4]", "right: [3, 2]",
                "p3at_sim.yaml: robot.drives.right[1]: node id 2 used twice"},
        BadCase{
            "HostIdIsADrive", "robot/p3at_sim.yaml", "host_node_id: 100", "host_node_id: 4",
            "p3at_sim.yaml: robot.drives.host_node_id: expected a node id no drive uses, got 4"},
        BadCase{"HeartbeatTimeoutShort", "robot/p3at_sim.yaml", "heartbeat_timeout: 0.35",
                "heartbeat_timeout: 0.05",
                "p3at_sim.yaml: robot.drives.heartbeat_timeout: expected more than "
                "heartbeat_period (0.1 s)"},
        BadCase{"MountShape", "robot/p3at_sim.yaml", "{xyz: [0.25, 0.0, 0.30]", "{xyz: [0.25, 0.0]",
                "p3at_sim.yaml: robot.sensors.horizontal_lidar.mount.xyz: expected a list of 3 "
                "numbers in [-10, 10], got a list"},
        BadCase{"ScannerRangeOrder", "robot/p3at_sim.yaml",
                "      range_min: 0.023\n      range_max: 30.0",
                "      range_min: 9.0\n      range_max: 8.0",
                "p3at_sim.yaml: robot.sensors.coronal_lidar.range_max: expected a value above "
                "range_min"},
        BadCase{"LidarRangeTooShort", "robot/p3at_sim.yaml", "      range_max: 100.0",
                "      range_max: 0.1",
                "p3at_sim.yaml: robot.sensors.spinning_lidar.range_max: expected a number in [1, "
                "300], got 0.1"},
        BadCase{"DepthSmoothEven", "default.yaml", "smooth_px: 9 ", "smooth_px: 8 ",
                "default.yaml: perception.stair_vision.depth_edges.smooth_px: expected an odd "
                "number of columns"},
        BadCase{"CameraGateTurn", "default.yaml", "      rotation_deg: 2.0\n      refresh: 1.0",
                "      rotation_deg: 200\n      refresh: 1.0",
                "default.yaml: perception.stair_vision.min_motion.rotation_deg: expected a number "
                "in [0, 180], got 200"},
        BadCase{"DegenerateWall", "worlds/office.yaml", "{a: [0, -1.5], b: [13.5, -1.5]",
                "{a: [0, -1.5], b: [0, -1.5]",
                "office.yaml: walls[0].b: expected a point distinct from a"},
        BadCase{"WorldUnknownKey", "worlds/office.yaml", "ceiling: 2.8", "ceiling: 2.8\nfloor: 0",
                "office.yaml: floor: unknown key"},
        BadCase{"DoorUnknownKey", "worlds/office.yaml", "width: 0.9, height: 2.1}",
                "width: 0.9, height: 2.1, colour: red}",
                "office.yaml: doors[0].colour: unknown key (expected one of: center, height, "
                "width, yaw)"},
        BadCase{"DoorNotOnAWall", "worlds/office.yaml", "{center: [3.0, -1.5]",
                "{center: [3.0, -0.5]",
                "office.yaml: doors[0]: expected a door on a wall (centre within half the "
                "thickness of a wall's centre line"},
        BadCase{"NegativeDoorWidth", "worlds/office.yaml", "width: 0.9, height: 2.1}",
                "width: -0.9, height: 2.1}",
                "office.yaml: doors[0].width: expected a number in [0.3, 20], got -0.9"},
        BadCase{"NegativeBoxSize", "worlds/office.yaml", "size: [0.6, 0.5, 0.8]",
                "size: [-0.6, 0.5, 0.8]",
                "office.yaml: boxes[0].size[0]: expected a number in [0.01, 1000], got '-0.6'"},
        BadCase{"NegativeStairRise", "worlds/office.yaml", "\nboxes:",
                "\nstairs:\n  - {base: [3, 3], yaw: 0, steps: 4, rise: -0.17, run: 0.28, width: "
                "1}\nboxes:",
                "office.yaml: stairs[0].rise: expected a number in [0.01, 1], got -0.17"},
        BadCase{"BoxBelowFloor", "worlds/office.yaml", "{center: [6.0, 1.05, 0.4]",
                "{center: [6.0, 1.05, 0.1]",
                "office.yaml: boxes[0].center: expected a box standing on or above the floor"},
        BadCase{"OverlappingOpenings", "worlds/office.yaml", "{center: [8.0, -1.5]",
                "{center: [3.5, -1.5]",
                "office.yaml: doors[1]: expected an opening that does not "
                "overlap doors[0] on walls[0]"},
        BadCase{"StartInsideAWall", "worlds/office.yaml", "start: {x: 1.0, y: 0.0",
                "start: {x: 0.1, y: 0.0",
                "office.yaml: robot.start: expected a start pose where the robot's footprint "
                "(0.63 x 0.5 m) is clear, it overlaps walls["},
        BadCase{"FaultUnknownSensor", "missions/office.yaml", "  speed: 0.3",
                "  speed: 0.3\n  faults:\n    - {kind: sensor_dropout, sensor: sonar, at: 1, "
                "duration: 1}",
                "office.yaml: mission.faults[0].sensor: expected one of the robot's sensors: "
                "coronal_lidar, horizontal_lidar, spinning_lidar, rgbd, imu, got 'sonar'"},
        BadCase{"FaultNodeNotADrive", "missions/office.yaml", "  speed: 0.3",
                "  speed: 0.3\n  faults:\n    - {kind: heartbeat_loss, node: 9, at: 1, duration: "
                "1}",
                "office.yaml: mission.faults[0].node: expected the node id of one of the robot's "
                "drives, got 9"},
        BadCase{"KidnapIntoACabinet", "missions/office.yaml", "  speed: 0.3",
                "  speed: 0.3\n  faults:\n    - {kind: kidnap, at: 1, to: [6.0, 1.0, 0.0]}",
                "office.yaml: mission.faults[0].to: expected a pose where the robot's footprint "
                "(0.63 x 0.5 m) is clear, it overlaps boxes[0]"},
        BadCase{"SetPoseIntoAWall", "missions/office.yaml", "  speed: 0.3",
                "  speed: 0.3\n  faults:\n    - {kind: set_pose, at: 1, pose: [0.0, 0.0, 0.0]}",
                "office.yaml: mission.faults[0].pose: expected a pose where the robot's footprint "
                "(0.63 x 0.5 m) is clear, it overlaps walls[2]"},
        BadCase{"SpeedAboveLimit", "missions/office.yaml", "  speed: 0.3", "  speed: 0.9",
                "office.yaml: mission.speed: expected at most the robot's max_speed (0.7 m/s), got "
                "0.9"},
        BadCase{"MissingFile", "missions/office.yaml", "../worlds/office.yaml",
                "../worlds/nowhere.yaml", "worlds/nowhere.yaml: cannot read file"},
        BadCase{"YamlSyntax", "missions/office.yaml", "  name: office", "  name: [office",
                "missions/office.yaml:"},
        BadCase{"NegativeSeed", "missions/office.yaml", "seed: 1", "seed: -4",
                "office.yaml: mission.seed: expected an integer in [0, "}),
    [](const ::testing::TestParamInfo<BadCase>& param_info) {
      return std::string(param_info.param.name);
    });

TEST(Config, ShippedMissionLoads) {
  const MissionConfig m =
      load_mission(std::string(STRIDER_SOURCE_DIR) + "/config/missions/office.yaml");
  EXPECT_EQ(m.name, "office");
  EXPECT_EQ(m.robot.name, "p3at-sim");
  EXPECT_TRUE(m.robot.coronal_lidar.has_value());
  EXPECT_EQ(m.robot.drives.left.size(), 2U);
  EXPECT_EQ(m.robot.drives.right.size(), 2U);
  ASSERT_EQ(m.params.groups.size(), 7U);
  EXPECT_EQ(m.params.groups[0].name, "fast");
  EXPECT_EQ(m.params.groups[3].name, "slow");
  EXPECT_EQ(m.params.groups[4].name, "planning");
  EXPECT_EQ(m.params.groups[5].name, "vision");
  EXPECT_EQ(m.params.groups[6].name, "localization");
  EXPECT_EQ(m.params.localization.source, LocalizationConfig::Source::kSlam);
  EXPECT_TRUE(m.params.localization.slam.loop_closure);
  EXPECT_TRUE(m.params.stair_vision.enabled);
  EXPECT_EQ(m.params.stair_vision.vision.dilate_width, 20U);
  EXPECT_EQ(m.params.stair_vision.vision.dilate_height, 10U);
  EXPECT_EQ(m.params.stair_vision.vision.canny_low, 25U);
  EXPECT_EQ(m.params.stair_vision.vision.canny_high, 40U);
  EXPECT_TRUE(m.params.stair_vision.vision.depth_edges);
  EXPECT_EQ(m.params.stair_vision.vision.edge_depth_px, 5U);
  EXPECT_DOUBLE_EQ(m.params.stair_vision.min_motion.translation, 0.05);
  EXPECT_NEAR(m.params.stair_vision.min_motion.rotation, 2.0 * M_PI / 180.0, 1e-12);
  EXPECT_DOUBLE_EQ(m.params.stair_vision.refresh_s, 1.0);
  // Goal navigation with the documented defaults.
  EXPECT_EQ(m.navigate, MissionConfig::Navigate::kGoals);
  EXPECT_EQ(m.params.navigation.dwa.mode, nav::StepMode::kContinuous);
  EXPECT_TRUE(m.params.navigation.planner.use_astar);
  EXPECT_TRUE(m.params.navigation.mapping.local_counters);
  EXPECT_EQ(m.params.navigation.mapping.visit_threshold, 5U);
  EXPECT_FALSE(m.robot.base.climbs_stairs);
  // The streaming-grid defaults of the paper.
  EXPECT_EQ(m.params.streaming.static_grid.cells(0), 800U);
  EXPECT_EQ(m.params.streaming.static_grid.cells(2), 20U);
  EXPECT_EQ(m.params.streaming.rolling_grid.cells(0), 80U);
  EXPECT_EQ(m.params.streaming.rolling_grid.cells(2), 15U);
  EXPECT_EQ(m.params.streaming.point_ring.capacity(), 180U * 40U * 1080U);
  EXPECT_DOUBLE_EQ(m.params.streaming.alpha, 0.75);
  EXPECT_GE(m.world.spec.walls.size(), 4U);
}

// Every shipped world loads alone and, with the default mission's robot, starts it clear; the
// four the simulation issue asks for are there, with what each must contain.
TEST(Config, EveryShippedWorldLoads) {
  const fs::path dir = fs::path(STRIDER_SOURCE_DIR) / "config" / "worlds";
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".yaml") continue;
    ++n;
    SCOPED_TRACE(e.path().string());
    const WorldConfig w = load_world(e.path().string());
    EXPECT_FALSE(w.spec.name.empty());
    EXPECT_FALSE(w.route.empty());
    const MissionConfig m = load_mission(
        std::string(STRIDER_SOURCE_DIR) + "/config/missions/office.yaml", e.path().string());
    EXPECT_EQ(m.world.spec.name, w.spec.name);
  }
  EXPECT_GE(n, 4U);
  const std::string base = dir.string() + "/";
  const WorldConfig office = load_world(base + "office.yaml");
  EXPECT_GE(office.spec.doors.size(), 4U);
  double wmin = 9, wmax = 0;
  for (const auto& d : office.spec.doors)
    wmin = std::min(wmin, d.width), wmax = std::max(wmax, d.width);
  EXPECT_LE(wmin, 0.8 + 1e-9);
  EXPECT_GE(wmax, 1.1 - 1e-9);
  const WorldConfig basement = load_world(base + "basement.yaml");
  EXPECT_GE(basement.spec.recesses.size(), 2U);
  EXPECT_GE(basement.spec.boxes.size(), 5U);
  EXPECT_GE(basement.spec.doors.size(), 2U);
  const WorldConfig stairwell = load_world(base + "stairwell.yaml");
  ASSERT_EQ(stairwell.spec.stairs.size(), 2U);
  EXPECT_NE(stairwell.spec.stairs[0].rise, stairwell.spec.stairs[1].rise);
  EXPECT_NE(stairwell.spec.stairs[0].run, stairwell.spec.stairs[1].run);
  EXPECT_NE(stairwell.spec.stairs[0].width, stairwell.spec.stairs[1].width);
  const WorldConfig hall = load_world(base + "hall.yaml");
  EXPECT_GE(hall.spec.boxes.size(), 8U);
  EXPECT_GE(hall.goals.size(), 2U);
}

// The shipped real robot: every sensor on a Linux link, with the keys docs/sensors.md lists.
TEST(Config, ShippedRealRobotNamesEveryLink) {
  const RobotConfig r =
      load_robot(std::string(STRIDER_SOURCE_DIR) + "/config/robot/p3at_linux.yaml");
  ASSERT_TRUE(r.coronal_lidar && r.horizontal_lidar && r.spinning_lidar && r.rgbd);
  EXPECT_EQ(r.coronal_lidar->backend, "linux");
  EXPECT_EQ(r.coronal_lidar->device.rfind("/dev/serial/by-id/", 0), 0U);
  EXPECT_EQ(r.coronal_lidar->baud, 115200U);
  EXPECT_EQ(r.horizontal_lidar->tcp, "192.168.0.10:10940");
  EXPECT_EQ(r.spinning_lidar->data_port, 2368);
  EXPECT_EQ(r.spinning_lidar->device_port, 2369);
  EXPECT_EQ(r.spinning_lidar->source, "192.168.1.200");
  EXPECT_EQ(r.rgbd->color_format, "YUYV");
  EXPECT_EQ(r.rgbd->depth_format, "Z16");
  EXPECT_FALSE(r.rgbd->depth_device.empty());
  EXPECT_EQ(r.imu.backend, "linux");
  EXPECT_EQ(r.imu.baud, 921600U);
  EXPECT_EQ(r.can.backend, "socketcan");
  EXPECT_EQ(r.estop.backend, "gpiod");
  // Link keys left out take their defaults (a C16 has its DIFOP port).
  const RobotConfig sim =
      load_robot(std::string(STRIDER_SOURCE_DIR) + "/config/robot/p3at_sim.yaml");
  EXPECT_EQ(sim.spinning_lidar->device_port, 2369);  // c16
  EXPECT_TRUE(sim.horizontal_lidar->tcp.empty());
}

TEST(Config, FaultScheduleIsRead) {
  const MissionConfig m =
      load_mission(std::string(STRIDER_SOURCE_DIR) + "/config/missions/office_faults.yaml");
  ASSERT_EQ(m.faults.size(), 12U);
  EXPECT_EQ(m.faults[0].kind, FaultKind::kSensorDropout);
  EXPECT_EQ(m.faults[0].sensor, "coronal_lidar");
  EXPECT_DOUBLE_EQ(m.faults[0].duration, 1.5);
  EXPECT_EQ(m.faults[2].kind, FaultKind::kPoseJump);
  EXPECT_DOUBLE_EQ(m.faults[2].jump[1], -0.4);
  EXPECT_EQ(m.faults[4].kind, FaultKind::kReenable);
  EXPECT_EQ(m.faults[5].node, 3);
  EXPECT_EQ(m.faults[9].kind, FaultKind::kEstopRelease);
  EXPECT_EQ(m.faults[11].kind, FaultKind::kCommandSilence);
  EXPECT_DOUBLE_EQ(m.faults[11].duration, 1.5);
  const MissionConfig k =
      load_mission(std::string(STRIDER_SOURCE_DIR) + "/config/missions/office_kidnap.yaml");
  ASSERT_EQ(k.faults.size(), 1U);
  EXPECT_EQ(k.faults[0].kind, FaultKind::kKidnap);
  EXPECT_DOUBLE_EQ(k.faults[0].at, 20.0);
  EXPECT_DOUBLE_EQ(k.faults[0].jump[0], 12.0);
  EXPECT_DOUBLE_EQ(k.faults[0].jump[1], 6.0);
  EXPECT_NEAR(k.faults[0].jump[2], 1.5708, 1e-9);
  EXPECT_FALSE(k.map_file.empty());
  const MissionConfig l =
      load_mission(std::string(STRIDER_SOURCE_DIR) + "/config/missions/office_lookalike.yaml");
  ASSERT_EQ(l.faults.size(), 2U);
  EXPECT_EQ(l.faults[1].kind, FaultKind::kSetPose);
  EXPECT_DOUBLE_EQ(l.faults[1].jump[0], 8.3);
  EXPECT_DOUBLE_EQ(l.faults[1].jump[2], 0.15);
}

// The drive bench commands: usage errors, and a robot file that does not name real hardware
// (or hardware this kernel lacks) stops them with the reason, before anything is sent.
TEST(Cli, DriveTestAndSimDrivesRefuseWhatTheyCannotDrive) {
  EXPECT_EQ(run_cli({"drive-test", "--help"}).code, 0);
  EXPECT_EQ(run_cli({"sim-drives", "--help"}).code, 0);
  EXPECT_EQ(run_cli({"drive-test"}).code, 2);
  EXPECT_EQ(run_cli({"drive-test", "--robot", "r.yaml", "--out"}).code, 2);
  EXPECT_EQ(run_cli({"drive-test", "--robot", "r.yaml", "--out", "o", "--speed", "-1"}).code, 2);
  const std::string sim_robot = std::string(STRIDER_SOURCE_DIR) + "/config/robot/p3at_sim.yaml";
  const CliResult r = run_cli({"drive-test", "--robot", sim_robot.c_str(), "--out", "/tmp/x"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("robot.can.backend: expected socketcan, got 'sim'"), std::string::npos)
      << r.err;
  // A real robot file on a machine without that interface: a run-time failure naming it.
  const std::string target = std::string(STRIDER_SOURCE_DIR) + "/tests/target/robot_amd64.yaml";
  const CliResult t = run_cli(
      {"drive-test", "--robot", target.c_str(), "--out", "/tmp/x", "--interface", "nocan9"});
  EXPECT_EQ(t.code, 1);
  EXPECT_NE(t.err.find("CAN interface nocan9: "), std::string::npos) << t.err;
}

TEST(Cli, UsageErrorsExitWith2AndHelpWith0) {
  EXPECT_EQ(run_cli({}).code, 2);
  EXPECT_EQ(run_cli({"fly"}).code, 2);
  EXPECT_EQ(run_cli({"run"}).code, 2);
  EXPECT_EQ(run_cli({"run", "--config", "x.yaml", "--out", "o", "--seed", "-1"}).code, 2);
  EXPECT_EQ(run_cli({"run", "--config", "x.yaml", "--out", "o", "--duration", "abc"}).code, 2);
  const CliResult help = run_cli({"run", "--help"});
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.out.find("--duration SECONDS"), std::string::npos);
  EXPECT_EQ(run_cli({"--help"}).code, 0);
  EXPECT_EQ(run_cli({"version", "--help"}).code, 0);
  EXPECT_EQ(run_cli({"eval", "--help"}).code, 0);
  const CliResult v = run_cli({"version"});
  EXPECT_EQ(v.code, 0);
  EXPECT_EQ(v.out.rfind("strider ", 0), 0U);
}

}  // namespace
}  // namespace strider::app
