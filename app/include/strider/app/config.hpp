#pragma once
// Strict configuration: a mission file names a robot file, a parameter file and a world file.
// Every key is checked: unknown, missing, wrongly typed or out-of-range values stop start-up
// with one line naming the file, the key path and what was expected (exit code 2).
#include <array>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "strider/core/geometry.hpp"
#include "strider/hal/rgbd_camera.hpp"
#include "strider/hal/sim/world_spec.hpp"
#include "strider/nav/command_limiter.hpp"
#include "strider/nav/costmap.hpp"
#include "strider/nav/dwa.hpp"
#include "strider/nav/global_planner.hpp"
#include "strider/nav/navigator.hpp"
#include "strider/perception/occupancy_map.hpp"
#include "strider/perception/params.hpp"
#include "strider/perception/slam2d.hpp"
#include "strider/perception/stair_classifier.hpp"
#include "strider/perception/stair_vision.hpp"
#include "strider/perception/structures.hpp"

namespace strider::app {

// Thrown only during start-up; the CLI turns it into one line on stderr and exit code 2.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct MountConfig {
  double xyz[3] = {0, 0, 0};
  double rpy[3] = {0, 0, 0};
  [[nodiscard]] core::Pose3 pose() const {
    return core::Pose3::from_xyz_rpy(xyz[0], xyz[1], xyz[2], rpy[0], rpy[1], rpy[2]);
  }
};

// A sensor's backend: `sim` (the simulated sensor), `wire` (the Linux driver against the
// simulated device over real kernel interfaces) or `linux` (the real device, at the link keys
// below; read by `strider sensor-check robot`, refused by a simulated mission).
struct ScannerConfig {
  std::string backend;  // sim | wire | linux
  // The link, with backend linux exactly one of: a tty, host:port, or VID:PID[:SERIAL].
  std::string device;
  std::string tcp;
  std::string usb;
  bool usb_reset = false;
  std::uint32_t baud = 115200;
  double rate_hz = 40.0;
  std::uint32_t steps = 1081;
  double fov_deg = 270.0;
  double range_min = 0.023;
  double range_max = 30.0;
  MountConfig mount{};
};

struct SpinningLidarConfig {
  std::string backend;  // sim | wire | linux
  std::string model;    // c16 | vlp16
  std::uint16_t data_port = 2368;
  std::uint16_t device_port = 0;  // C16 DIFOP (2369); 0 none
  std::string source;             // accepted sender address; empty: any
  std::uint16_t channels = 16;
  double rate_hz = 10.0;
  double azimuth_step_deg = 0.2;
  double fov_min_deg = -15.0;
  double fov_max_deg = 15.0;
  double range_min = 0.2;
  double range_max = 100.0;
  MountConfig mount{};
};

struct RgbdConfig {
  std::string backend;                // sim | linux
  std::string device;                 // the colour node
  std::string depth_device;           // empty: colour only
  std::string color_format = "YUYV";  // YUYV | MJPG
  std::string depth_format = "Z16";   // Z16 | Y16
  double pair_ms = 10.0;
  std::uint32_t width = 640;
  std::uint32_t height = 480;
  double rate_hz = 30.0;
  double fx = 615.0, fy = 615.0, cx = 320.0, cy = 240.0;
  double range_max = 10.0;
  MountConfig mount{};
  // The image geometry the HAL's cameras take.
  [[nodiscard]] hal::CameraIntrinsics intrinsics() const {
    hal::CameraIntrinsics k;
    k.width = width;
    k.height = height;
    k.fx = static_cast<float>(fx);
    k.fy = static_cast<float>(fy);
    k.cx = static_cast<float>(cx);
    k.cy = static_cast<float>(cy);
    return k;
  }
};

struct ImuConfig {
  std::string backend;         // sim | wire | linux
  std::string device;          // a serial tty, or
  std::uint16_t udp_port = 0;  // the UDP port a flight controller sends to
  std::uint32_t baud = 921600;
  double rate_hz = 200.0;
  MountConfig mount{};
};

struct CanConfig {
  std::string backend;
  std::string interface_name;
  std::uint32_t rx_queue = 256;
};

// The wheel drives: CANopen CiA 402 or ODrive (CANSimple) controllers, one axis per wheel.
struct DrivesConfig {
  std::string protocol;            // cia402 | odrive
  std::int8_t mode = 3;            // 3 profile velocity, 9 cyclic synchronous velocity
  std::vector<std::uint8_t> left;  // node ids, front to back
  std::vector<std::uint8_t> right;
  double gear_ratio = 38.3;              // motor turns per wheel turn
  double encoder_counts_per_rev = 2000;  // at the motor, after quadrature
  bool invert_right = true;              // right motors mounted mirrored
  std::uint8_t host_node_id = 100;
  double heartbeat_period_s = 0.1;
  double heartbeat_timeout_s = 0.35;
  double transition_timeout_s = 0.5;
  bool sync = true;                // CiA 402: SYNC producer on; TPDOs on SYNC (else timers)
  double quick_stop_decel = 12.0;  // wheel rad/s^2 the drives' quick stop ramps at
  [[nodiscard]] double counts_per_rad() const {
    return gear_ratio * encoder_counts_per_rev / (2.0 * 3.14159265358979323846);
  }
};

// Simulation-only properties of the robot (ignored by the Linux backends).
struct RobotSimConfig {
  double drive_time_constant = 0.08;  // s
  double collision_height = 0.5;      // m: solids whose bottom is higher pass over the robot
  double odometry_scale_error = 0.0;
  double odometry_yaw_drift = 0.0;  // rad per sqrt(m)
  double pose_xy_noise = 0.0;       // m
  double pose_yaw_noise = 0.0;      // rad
  // Range sensors: sigma up to near_limit, sigma beyond it; returns lost beyond grazing_deg.
  double range_sigma_near = 0.01, range_sigma_far = 0.03, range_near_limit = 10.0;
  double grazing_deg = 85.0;
  double depth_noise_k = 0.001;  // RGB-D depth sigma = k * z^2 (m)
};

struct GpioLineConfig {
  std::string backend;     // sim | gpiod
  std::string chip;        // path, name, label or number (libgpiod lookup)
  std::uint32_t line = 0;  // offset, unless line_name is set
  std::string line_name;
  bool active_low = false;
  double debounce_s = 0.0;  // inputs only
};

// The safety chain's own limits (docs/drive.md).
struct SafetyConfig {
  std::uint32_t control_slip_limit = 3;  // control-group slips within one second: quick stop
  double quick_stop_time = 1.5;          // s a quick stop may take before torque is dropped
};

struct BaseConfig {
  std::string type;  // skid_steer | differential
  double track_width = 0.4;
  double wheel_radius = 0.11;
  double skid_multiplier = 1.0;
  double length = 0.63, width = 0.50;  // collision footprint, m
  bool climbs_stairs = false;          // stairs are lethal in the costmap unless true
  nav::VelocityLimits limits{};
};

// The operator's control socket and the real robot's bring-up (docs/robot.md).
struct ControlConfig {
  std::string socket;           // a Unix domain socket path; empty: no control socket
  std::string group;            // the group that may use it besides the owner (empty: own)
  double startup_timeout = 10;  // s for every device to deliver and every drive to come up
};

struct RobotConfig {
  std::string file;
  std::string name;
  BaseConfig base{};
  std::optional<ScannerConfig> coronal_lidar;
  std::optional<ScannerConfig> horizontal_lidar;
  std::optional<SpinningLidarConfig> spinning_lidar;
  std::optional<RgbdConfig> rgbd;
  ImuConfig imu{};
  CanConfig can{};
  DrivesConfig drives{};
  RobotSimConfig sim{};
  GpioLineConfig estop{};
  GpioLineConfig motor_enable{};
  SafetyConfig safety{};
  ControlConfig control{};
};

struct GroupConfig {
  std::string name;
  int priority = 50;
  int cpu = -1;
};

// navigation: in the parameter file (docs/navigation.md).
struct NavigationConfig {
  perception::OccupancyParams mapping{};  // origin and size come from the world at init
  double map_margin = 2.0;                // m around the world's extent
  double local_size = 8.0;                // m, side of the rolling local costmap
  nav::InflationParams inflation{};       // inscribed radius from the footprint
  double obstacle_min_height = 0.05, obstacle_max_height = 1.6;  // m, what marks obstacles
  double obstacle_range = 4.0;     // m: hits farther away do not mark the local costmap
  double raytrace_range = 5.0;     // m: clearing reaches this far along a ray
  std::uint32_t depth_stride = 8;  // RGB-D: every n-th pixel in both directions feeds the maps
  nav::PlannerParams planner{};
  nav::DwaParams dwa{};
  nav::NavigatorParams navigator{};
  std::uint32_t backpressure_chunks = 2;  // queued chunks above which the robot slows
  double backpressure_speed = 0.5;        // share of the top speed while perception trails
};

// The RGB-D stair detector (docs/perception.md, "RGB-D stairs").
struct StairVisionConfig {
  bool enabled = true;
  std::string model;  // the classifier file, resolved against the params file's directory
  perception::StairVisionParams vision{};
  std::uint32_t ring_frames = 4;  // camera -> detector FIFO; older frames are dropped, counted
  bool rule_set = false;          // the params file overrides the model's decision rule
  perception::StairRule rule = perception::StairRule::kBoth;
  double margin = 0.0;
  std::uint32_t confirm_frames = 3;  // camera-only flights count from this many detections
  // A frame is looked at only when the camera moved this much since the last one looked at,
  // or refresh_s passed.
  perception::MotionGate min_motion{0.05, 2.0 * M_PI / 180.0};
  double refresh_s = 1.0;
};

// The robot's pose estimate (docs/localization.md).
struct LocalizationConfig {
  enum class Source { kSlam, kOdometry, kSimulator };
  // slam: the horizontal lidar matched against its submaps, seeded by the fused wheel + gyro
  // odometry; odometry: the fused odometry alone; simulator: the simulator's pose with the
  // robot file's odometry errors (simulation only, for comparisons).
  Source source = Source::kSlam;
  perception::SlamParams slam{};
  std::uint32_t scan_queue = 8;               // scans between scan_ingest and the localizer
  double max_rate_hz = 40.0;                  // scans matched per second at most
  std::uint32_t loop_searches_per_cycle = 4;  // loop-closure searches per localization cycle
};

struct ParamsConfig {
  std::string file;
  std::int64_t base_tick_us = 5000;
  bool lock_memory = true;
  bool sched_fifo = true;
  std::vector<GroupConfig> groups;
  perception::StreamingParams streaming{};
  perception::StructureParams structures{};
  StairVisionConfig stair_vision{};
  LocalizationConfig localization{};
  NavigationConfig navigation{};
  double progress_period_s = 10.0;
};

struct WorldConfig {
  std::string file;
  hal::sim::WorldSpec spec;  // name, ceiling, walls, doors, recesses, stairs, boxes
  core::Pose2 start{};
  std::vector<std::array<double, 2>> route;
  std::vector<std::array<double, 2>> goals;
};

enum class FaultKind : std::uint8_t {
  kSensorDropout,
  kNanRanges,
  kPoseJump,
  kKidnap,   // the simulated robot is carried elsewhere; nothing but its scans can tell
  kSetPose,  // not a fault: the operator tells the robot where it is (strider ctl pose)
  kCanBusOff,
  kHeartbeatLoss,
  kEstopPress,
  kEstopRelease,
  kCommandSilence,  // the navigator stops sending velocity commands (a hung planner)
  kReenable,        // an operator's explicit re-enable of motion (not a fault: an action)
};
const char* fault_name(FaultKind k);

// One scheduled fault: from `at` for `duration` seconds (0 for instantaneous ones).
struct FaultConfig {
  FaultKind kind = FaultKind::kSensorDropout;
  double at = 0.0;
  double duration = 0.0;
  std::string sensor;          // dropout, nan_ranges
  std::uint8_t node = 0;       // heartbeat_loss
  double jump[3] = {0, 0, 0};  // pose_jump: dx, dy, dyaw; kidnap, set_pose: x, y, yaw (world)
};

struct MissionConfig {
  std::string file;
  std::string name;
  double duration_s = 60.0;  // the longest the run may take; it ends when the route is done
  std::uint64_t seed = 1;
  double speed = 0.3;  // cruise speed, m/s (the planner's top speed too)
  // goals: plan to each of the world's goals (or the mission's own); route: follow the
  // world's route with the pure-pursuit follower (perception experiments on a fixed path).
  enum class Navigate : std::uint8_t { kGoals, kRoute } navigate = Navigate::kGoals;
  std::string map_file;  // a map_server map: the static layer's prior, localized on (optional)
  std::vector<FaultConfig> faults;
  RobotConfig robot;
  ParamsConfig params;
  // No world: the real robot (the robot file's linux devices), which starts at `start` in
  // its own map frame and maps `area` (min x, min y, max x, max y); goals come from the
  // mission (world.goals holds them) and from `strider ctl`.
  bool has_world = true;
  WorldConfig world;
  core::Pose2 start{};
  double area[4] = {-20.0, -20.0, 20.0, 20.0};
};

// Loads and validates a mission and the files it names (paths relative to the mission file).
// Throws ConfigError with the one-line message.
// world_override replaces the mission's world file (strider run --world).
MissionConfig load_mission(const std::string& path, const std::string& world_override = {});

// Loads one robot file alone (strider drive-test, strider sim-drives).
RobotConfig load_robot(const std::string& path);

// Loads one parameter file alone (strider map).
ParamsConfig load_params(const std::string& path);

// Loads one world file alone (strider eval).
WorldConfig load_world(const std::string& path);

}  // namespace strider::app
