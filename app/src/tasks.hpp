#pragma once
// The tasks of the static table. Each owns its buffers (sized at init from config) and keeps
// counters for the report; run() is what the scheduler calls and must not allocate.
#include <cstdint>

#include "strider/core/arena.hpp"
#include "strider/core/fixed_vector.hpp"
#include "strider/core/geometry.hpp"
#include "strider/hal/can_bus.hpp"
#include "strider/hal/gpio.hpp"
#include "strider/hal/imu.hpp"
#include "strider/hal/laser_scanner.hpp"
#include "strider/hal/rgbd_camera.hpp"
#include "strider/hal/spinning_lidar.hpp"
#include "strider/nav/command_limiter.hpp"
#include "strider/perception/depth_summary.hpp"
#include "strider/perception/scan_projector.hpp"

namespace strider::app {

// Where the robot is, as a pose estimator would hand it over (ground truth in simulation).
struct PoseSource {
  const core::Pose2* pose = nullptr;
  [[nodiscard]] core::Pose3 world_from_body() const { return pose->to_pose3(); }
};

struct ImuTask {
  hal::Imu* imu = nullptr;
  core::FixedVector<hal::ImuSample> buffer;
  hal::ImuSample last{};
  std::uint64_t samples = 0;
  std::uint64_t overflows = 0;  // the buffer filled: more samples were pending than expected

  [[nodiscard]] bool init(core::Arena& arena, hal::Imu& device, double rate_hz,
                          core::TimeNs period);
  void run(core::TimeNs now);
};

// Fail-safe: a line that cannot be read counts as pressed.
struct EstopTask {
  hal::GpioInput* input = nullptr;
  bool pressed = true;  // until the first good read says otherwise
  std::uint64_t presses = 0;
  std::uint64_t read_failures = 0;
  core::TimeNs last_press = -1;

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
  core::TimeNs last_stamp = -1;
};

struct ScanTask {
  static constexpr std::size_t kMaxScanners = 2;
  ScannerSlot slots[kMaxScanners];
  std::size_t count = 0;
  PoseSource pose{};
  perception::ScanProjector projector;
  std::uint64_t read_errors = 0;

  [[nodiscard]] bool add(core::Arena& arena, hal::LaserScanner& device, const core::Pose3& mount,
                         std::uint16_t sensor_id, const char* name);
  void run(core::TimeNs now);
};

struct LidarTask {
  hal::SpinningLidar* device = nullptr;
  core::Pose3 mount{};
  PoseSource pose{};
  core::FixedVector<hal::LidarPoint> batch_points;
  perception::ScanProjector projector;
  std::uint64_t batches = 0;
  std::uint64_t sweeps = 0;
  std::uint64_t points = 0;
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
  std::uint64_t frames = 0;
  core::TimeNs last_stamp = -1;

  [[nodiscard]] bool init(core::Arena& arena, hal::RgbdCamera& device);
  void run(core::TimeNs now);
};

struct CanTask {
  hal::CanBus* bus = nullptr;
  std::uint64_t frames = 0;
  std::uint64_t bus_off_events = 0;
  hal::CanBusState last_state = hal::CanBusState::kErrorActive;

  void run(core::TimeNs now);
};

struct DriveTask {
  explicit DriveTask(const nav::VelocityLimits& limits) : limiter(limits) {}
  nav::CommandLimiter limiter;
  const EstopTask* estop = nullptr;
  hal::GpioOutput* motor_enable = nullptr;
  nav::VelocityCommand command{};
  std::uint64_t stopped_cycles = 0;
  std::uint64_t enable_write_failures = 0;

  void run(core::TimeNs now);
};

// Flags sensors whose data is older than a few of their periods.
struct HealthTask {
  struct Watch {
    const char* name = "";
    const core::TimeNs* last_stamp = nullptr;
    core::TimeNs max_age = 0;
    std::uint64_t stale_checks = 0;
  };
  static constexpr std::size_t kMaxWatches = 8;
  Watch watches[kMaxWatches];
  std::size_t count = 0;
  core::TimeNs first_run = -1;  // sensors get max_age from here to deliver their first data

  void watch(const char* name, const core::TimeNs* last_stamp, core::TimeNs max_age) {
    if (count < kMaxWatches) watches[count++] = Watch{name, last_stamp, max_age, 0};
  }
  void run(core::TimeNs now);
};

}  // namespace strider::app
