#pragma once
// The tasks of the static table. Each owns its buffers (sized at init from config) and keeps
// counters for the report; run() is what the scheduler calls and must not allocate. Tasks on
// different rate groups share only atomics, sequence-locked values and the event log.
#include <atomic>
#include <cstdint>

#include "control.hpp"
#include "event_log.hpp"
#include "planning.hpp"
#include "stair_task.hpp"
#include "strider/core/arena.hpp"
#include "strider/core/fixed_vector.hpp"
#include "strider/core/geometry.hpp"
#include "strider/core/seqlock.hpp"
#include "strider/hal/can_bus.hpp"
#include "strider/hal/canopen/cia402_master.hpp"
#include "strider/hal/clock.hpp"
#include "strider/hal/gpio.hpp"
#include "strider/hal/imu.hpp"
#include "strider/hal/laser_scanner.hpp"
#include "strider/hal/pose_source.hpp"
#include "strider/hal/rgbd_camera.hpp"
#include "strider/hal/spinning_lidar.hpp"
#include "strider/hal/wheel_drives.hpp"
#include "strider/nav/command_limiter.hpp"
#include "strider/nav/route_follower.hpp"
#include "strider/nav/safety_chain.hpp"
#include "strider/nav/skid_steer.hpp"
#include "strider/perception/chunk_pipeline.hpp"
#include "strider/perception/depth_summary.hpp"
#include "strider/perception/hit_grid.hpp"
#include "strider/perception/odom_filter.hpp"
#include "strider/perception/pose_history.hpp"
#include "strider/perception/scan_projector.hpp"
#include "strider/perception/stream_map.hpp"
#include "strider/perception/structures.hpp"

namespace strider::app {

// Where the robot is, as its pose estimator reports it.
struct PoseInput {
  hal::PoseSource* source = nullptr;
  hal::PoseEstimate last{};
  bool valid = false;
  const hal::PoseEstimate& read() {
    hal::PoseEstimate e;
    if (source->read(e).is_ok()) {
      last = e;
      valid = true;
    }
    return last;
  }
};

struct ImuTask {
  // The gyro's rate about the robot's z axis, integrated: the odometry's heading.
  struct Yaw {
    double angle = 0.0;  // rad since start
    core::TimeNs stamp = -1;
    double rate = 0.0;  // rad/s at stamp: moves the angle to a nearby time
    // The angle at t, near stamp (the wheels' measurement time).
    [[nodiscard]] double at(core::TimeNs t) const {
      return angle + rate * core::to_seconds(t - stamp);
    }
  };
  static constexpr core::TimeNs kMaxGap = 100'000'000;  // longer gaps are not integrated
  hal::Imu* imu = nullptr;
  core::Pose3 mount{};  // robot from IMU
  core::FixedVector<hal::ImuSample> buffer;
  hal::ImuSample last{};
  core::TimeNs last_stamp = -1;
  std::uint64_t samples = 0;
  std::uint64_t overflows = 0;  // the buffer filled: more samples were pending than expected
  std::uint64_t gaps = 0;       // sample gaps longer than kMaxGap (not integrated)
  core::SeqLock<Yaw> yaw_out;
  Yaw yaw{};

  [[nodiscard]] bool init(core::Arena& arena, hal::Imu& device, double rate_hz,
                          core::TimeNs period);
  void run(core::TimeNs now);
};

// Fail-safe: a line that cannot be read counts as pressed. A press stops every drive at
// once: from the backend's edge thread where it has one (libgpiod: the kernel's edge wakes
// it), else from this task's first look at the pressed line; the drive task's quick stop
// follows on the next control cycle either way.
struct EstopTask {
  static constexpr std::size_t kMaxPresses = 64;
  struct Press {
    core::TimeNs edge = -1;  // the line's edge time (kernel timestamp on Linux)
    core::TimeNs sent = -1;  // when the stop frames had been handed to the bus
  };
  hal::GpioInput* input = nullptr;
  hal::WheelDrives* drives = nullptr;
  EventLog* events = nullptr;
  std::atomic<bool> pressed{true};     // until the first good read says otherwise
  std::atomic<bool> read_once{false};  // the line has been read (pressed or not) at least once
  // Every press, however short: the drive task latches a stop for each new one it sees.
  std::atomic<std::uint64_t> presses{0};
  std::uint64_t read_failures = 0;
  core::TimeNs last_press = -1;
  bool hooked = false;  // the backend's edge thread calls on_edge()
  const hal::Clock* clock = nullptr;
  Press press_log[kMaxPresses];
  std::atomic<std::size_t> press_count{0};

  // Installs the edge hook where the backend has an edge thread.
  void attach_hook();
  static void on_edge(void* self, const hal::GpioEdge& edge);
  void run(core::TimeNs now);

 private:
  void stop_now(core::TimeNs edge_stamp);
  bool stop_sent_ = false;  // for the press in progress (task side)
};

// Counts inputs dropped whole for impossible values, and logs the first of each run of them.
struct MalformedRun {
  std::uint64_t count = 0;
  bool in_run = false;
  // Returns `bad`, so a caller can write `if (run.note(...)) continue;`.
  bool note(bool bad, core::TimeNs now, EventLog* events, const char* source) {
    if (bad) {
      ++count;
      if (!in_run && events != nullptr) events->record(now, EventKind::kMalformedScan, source);
    }
    in_run = bad;
    return bad;
  }
};

// Feeds the pose history every perception cycle, before the scans that are registered with it.
struct PoseFeedTask {
  PoseInput pose{};
  perception::PoseHistory* history = nullptr;
  void run(core::TimeNs now);
};

// The perception group's chunk pipeline (perception::ChunkPipeline: chunking, detection,
// labelling, the camera's flights), publishing the structures to the planner when they change.
struct ChunkTask {
  perception::ChunkPipeline pipeline;
  const perception::StructureMap* structures = nullptr;  // the pipeline's, published
  PerceptionOut* out = nullptr;  // structures and queue length for the planner
  std::uint32_t published = 0;
  [[nodiscard]] bool idle() const { return pipeline.idle(); }
  void run(core::TimeNs now);
};

struct ScannerSlot {
  hal::LaserScanner* device = nullptr;
  core::Pose3 mount{};
  std::uint16_t sensor_id = 0;
  const char* name = "";
  core::FixedVector<float> ranges;
  core::FixedVector<float> intensities;
  std::uint64_t scans = 0;
  std::uint64_t points = 0;
  MalformedRun malformed;         // scans with impossible ranges (inf, negative), dropped whole
  perception::ScanGate gate;      // scans taken while the robot stood still are not kept
  std::uint64_t kept_points = 0;  // points the stream map stored
  core::TimeNs last_stamp = -1;
};

struct ScanTask {
  static constexpr std::size_t kMaxScanners = 2;
  ScannerSlot slots[kMaxScanners];
  std::size_t count = 0;
  perception::PoseHistory* history = nullptr;
  perception::StreamMap* stream = nullptr;
  perception::ScanProjector projector;
  perception::HitGrid* map = nullptr;
  perception::MapFeed* feed = nullptr;  // the planning group's mapping input (goal navigation)
  EventLog* events = nullptr;
  struct LocalizationTask* localizer = nullptr;  // takes this slot's scans (localization)
  std::size_t localizer_slot = 0;
  std::uint64_t read_errors = 0;
  std::uint64_t no_pose = 0;  // scans before the first pose: nothing to register them with

  [[nodiscard]] bool add(core::Arena& arena, hal::LaserScanner& device, const core::Pose3& mount,
                         std::uint16_t sensor_id, const char* name);
  void run(core::TimeNs now);
};

struct LidarTask {
  hal::SpinningLidar* device = nullptr;
  core::Pose3 mount{};
  perception::PoseHistory* history = nullptr;
  perception::StreamMap* stream = nullptr;
  core::FixedVector<hal::LidarPoint> batch_points;
  perception::ScanProjector projector;
  perception::HitGrid* map = nullptr;
  EventLog* events = nullptr;
  perception::ScanGate gate;  // decided once per sweep, at its first batch
  bool sweep_starts = true;
  bool sweep_kept = false;
  std::uint64_t batches = 0;
  std::uint64_t sweeps = 0;
  std::uint64_t points = 0;
  std::uint64_t kept_points = 0;
  std::uint64_t no_pose = 0;
  MalformedRun malformed;  // batches with non-finite points, dropped whole
  core::TimeNs last_stamp = -1;

  [[nodiscard]] bool init(core::Arena& arena, hal::SpinningLidar& lidar,
                          const core::Pose3& mount_pose);
  void run(core::TimeNs now);
};

struct CameraTask {
  hal::RgbdCamera* camera = nullptr;
  core::FixedVector<std::uint8_t> color;
  core::FixedVector<std::uint16_t> depth;
  perception::DepthSummary last{};
  perception::MapFeed* feed = nullptr;  // depth points for the maps (goal navigation)
  const perception::PoseHistory* history = nullptr;
  core::Pose3 mount{};
  std::uint32_t depth_stride = 8;
  float max_range = 10.0F;
  std::uint64_t frames = 0;
  core::TimeNs last_stamp = -1;
  StairFrameRing* stairs = nullptr;  // the stair detector's FIFO: frames are read into it
  // Frames from where the last queued one was seen are not queued (the detector would find
  // the same flight in the same pixels again): counted, not dropped for want of room.
  perception::ViewGate stair_gate;
  std::uint64_t still_frames = 0;

  [[nodiscard]] bool init(core::Arena& arena, hal::RgbdCamera& device);
  void run(core::TimeNs now);
};

// Flags sensors whose data is older than a few of their periods; a stale sensor asks the
// drive for a safe stop until it delivers again.
struct HealthTask {
  struct Watch {
    const char* name = "";
    const core::TimeNs* last_stamp = nullptr;
    core::TimeNs max_age = 0;
    std::uint64_t stale_checks = 0;
    bool stale = false;
  };
  static constexpr std::size_t kMaxWatches = 8;
  Watch watches[kMaxWatches];
  std::size_t count = 0;
  core::TimeNs first_run = -1;  // sensors get max_age from here to deliver their first data
  EventLog* events = nullptr;
  std::atomic<const char*> stop_reason{nullptr};  // the first stale sensor, or none
  core::SeqLock<SensorStatus> status_out;         // for `strider ctl status`

  void watch(const char* name, const core::TimeNs* last_stamp, core::TimeNs max_age) {
    if (count < kMaxWatches) watches[count++] = Watch{name, last_stamp, max_age, 0, false};
  }
  void run(core::TimeNs now);
};

// The CAN side of the drive: the motor drivers' cycle (CiA 402 or ODrive), bus state and
// each axis' life cycle in the event log.
struct CanTask {
  static constexpr std::size_t kMaxAxes = 8;
  hal::CanBus* bus = nullptr;
  hal::WheelDrives* drives = nullptr;
  EventLog* events = nullptr;
  std::uint64_t bus_off_events = 0;
  hal::CanBusState last_state = hal::CanBusState::kErrorActive;
  hal::AxisPhase last_phase[kMaxAxes] = {};

  void run(core::TimeNs now);
};

// Wheel odometry from the encoders, integrated every control cycle and published as a pose
// stream (any rate group may read it).
class WheelOdometry final : public hal::PoseSource {
 public:
  [[nodiscard]] core::Status read(hal::PoseEstimate& out) override {
    if (updates_.load(std::memory_order_acquire) == 0) return core::Status::no_data();
    out = pose_.load();
    return core::Status::ok();
  }
  void publish(const hal::PoseEstimate& e) {
    pose_.store(e);
    updates_.fetch_add(1, std::memory_order_release);
  }
  [[nodiscard]] std::uint64_t updates() const { return updates_.load(std::memory_order_relaxed); }

 private:
  core::SeqLock<hal::PoseEstimate> pose_;
  std::atomic<std::uint64_t> updates_{0};
};

// Limits, the safety chain and the kinematics between a velocity command and the wheels.
struct DriveTask {
  explicit DriveTask(const nav::VelocityLimits& limits) : limiter(limits) {}
  nav::CommandLimiter limiter;
  nav::SkidSteer kinematics{};
  nav::SafetyChain chain;
  bool left[CanTask::kMaxAxes] = {};
  CanTask* can = nullptr;
  const EstopTask* estop = nullptr;
  const HealthTask* health = nullptr;
  hal::GpioOutput* motor_enable = nullptr;
  EventLog* events = nullptr;
  // The IMU's integrated yaw: the odometry turns by it while it is fresh (skid-steer wheels
  // slip sideways in every turn, the gyro does not); nullptr or stale: the wheels' own turn.
  const core::SeqLock<ImuTask::Yaw>* imu_yaw = nullptr;
  // The control group's slip counter (the scheduler's), and how many slips within the last
  // second stop the robot.
  const std::atomic<std::uint64_t>* control_slips = nullptr;
  std::uint32_t slip_limit = 3;
  core::TimeNs quick_stop_time = core::from_ms(1500);  // longest a quick stop may take
  double at_rest = 0.05;                               // rad/s per wheel: stopped
  nav::VelocityCommand command{};
  nav::SafetyDecision decision{};
  std::uint64_t stopped_cycles = 0;
  std::uint64_t enable_write_failures = 0;
  // The mission's (or the bench test's) start is its operator's enable: given once, when the
  // drives first come up. Every later enable after a safe stop must be asked for.
  bool enable_at_start = true;
  WheelOdometry odometry;
  double odometry_distance = 0.0;                    // m travelled by the wheels
  core::SeqLock<DriveStatus> status_out;             // for `strider ctl status`
  core::SeqLock<nav::VelocityCommand> velocity_out;  // the limiter's output, for the planner

  // An explicit enable (operator, mission step): taken on the next cycle. Any thread.
  void request_enable() { enable_requests_.fetch_add(1, std::memory_order_relaxed); }
  // An operator's stop: a latched safe stop (quick stop), left only by a new enable.
  void request_stop() { stop_requests_.fetch_add(1, std::memory_order_relaxed); }
  // Shutdown: hold (decelerate at the limits) until every wheel is at rest, then report done.
  void request_shutdown() { shutdown_.store(true, std::memory_order_relaxed); }
  // A fault (simulation): the wheel odometry jumps by (dx, dy, dyaw) in its own frame, as a
  // glitching encoder would make it; the localizer must not follow. Any thread.
  void request_odometry_jump(double dx, double dy, double dyaw) {
    jump_request_.store({dx, dy, dyaw});
    jump_requests_.fetch_add(1, std::memory_order_release);
  }
  [[nodiscard]] bool shutdown_done() const {
    return shutdown_done_.load(std::memory_order_acquire);
  }
  std::uint64_t odometry_imu_cycles = 0;    // cycles whose turn came from the gyro
  std::uint64_t odometry_wheel_cycles = 0;  // cycles whose turn came from the wheels
  void run(core::TimeNs now);

 private:
  void integrate_odometry(core::TimeNs now);
  void publish_status(bool estop_on, hal::CanBusState bus);
  std::atomic<std::uint64_t> enable_requests_{0};
  std::atomic<std::uint64_t> stop_requests_{0};
  std::uint64_t stops_seen_ = 0;
  std::atomic<bool> shutdown_{false};
  std::atomic<bool> shutdown_done_{false};
  core::SeqLock<core::Pose2> jump_request_{};
  std::atomic<std::uint64_t> jump_requests_{0};
  std::uint64_t jumps_seen_ = 0;
  core::Pose2 jump_offset_{};  // the injected jumps, summed
  core::TimeNs shutdown_since_ = -1;
  double last_imu_yaw_ = 0.0;
  core::TimeNs last_imu_stamp_ = -1;
  std::uint64_t enables_seen_ = 0;
  std::uint64_t presses_seen_ = 0;
  core::TimeNs safe_stop_since_ = -1;
  std::uint64_t slip_history_[50] = {};  // the slip counter over the last second of cycles
  std::size_t slip_cursor_ = 0;
  double last_left_ = 0.0, last_right_ = 0.0;
  bool have_wheels_ = false;
  core::Pose2 odom_{};
  core::TimeNs last_odom_time_ = -1;  // the encoders' measurement time of the last step
  perception::OdomFilter odom_filter_{};

 public:
  [[nodiscard]] const perception::OdomFilter& odom_filter() const { return odom_filter_; }
};

// Follows the route on the estimated pose, and cross-checks the estimate against wheel
// odometry: a jump the wheels did not make is a localisation fault, logged.
struct NavTask {
  nav::RouteFollower follower;
  PoseInput pose{};
  DriveTask* drive = nullptr;
  EventLog* events = nullptr;
  core::Pose2 previous{};
  core::TimeNs previous_stamp = -1;
  double jump_threshold = 0.3;  // m of disagreement within one cycle
  std::uint64_t pose_jumps = 0;
  bool done_logged = false;
  std::atomic<bool> silenced{false};  // a fault: commands held back (a hung planner)
  // Goal navigation: the planning group's command replaces the route follower.
  const core::SeqLock<nav::PlanCommand>* plan = nullptr;
  core::TimeNs plan_stamp = -1;
  std::uint64_t silenced_cycles = 0;

  void run(core::TimeNs now);
};

}  // namespace strider::app
