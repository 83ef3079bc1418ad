#pragma once
// One assembly per backend builds the robot file's devices; the robot program above it sees
// only the HAL interfaces in RobotDevices. Backends:
//   sim    simulated devices in a world (the plant steps the simulated clock in lockstep)
//   wire   the Linux drivers against simulated devices on ptys / loopback UDP (part of sim:
//          chosen per sensor with `backend: wire`, the world and plant are the same)
//   linux  the real devices: SCIP, UDP lidar, MAVLink, V4L2, SocketCAN, libgpiod
// Every backend feeds the same tasks from the same table (robot/assembly).
#include <cstddef>
#include <cstdint>

#include "strider/app/scheduler.hpp"
#include "strider/core/arena.hpp"
#include "strider/core/geometry.hpp"
#include "strider/hal/can_bus.hpp"
#include "strider/hal/clock.hpp"
#include "strider/hal/gpio.hpp"
#include "strider/hal/imu.hpp"
#include "strider/hal/laser_scanner.hpp"
#include "strider/hal/pose_source.hpp"
#include "strider/hal/rgbd_camera.hpp"
#include "strider/hal/spinning_lidar.hpp"
#include "strider/hal/wheel_drives.hpp"

namespace strider::app {

class JsonWriter;
class SimBackend;
class EventLog;
struct NavTask;
struct DriveTask;
class PoseMailbox;

struct ScannerDevice {
  hal::LaserScanner* device = nullptr;
  core::Pose3 mount{};
  const char* name = "";
};

// What the robot program is built from: interfaces only.
struct RobotDevices {
  static constexpr std::size_t kMaxScanners = 2;
  hal::Clock* clock = nullptr;  // device time: every stamp, the rate groups' clock
  ScannerDevice scanners[kMaxScanners];
  std::size_t scanner_count = 0;
  hal::SpinningLidar* lidar = nullptr;
  core::Pose3 lidar_mount{};
  hal::RgbdCamera* rgbd = nullptr;
  hal::Imu* imu = nullptr;
  hal::GpioInput* estop = nullptr;
  hal::GpioOutput* motor_enable = nullptr;
  hal::CanBus* can = nullptr;
  // An outside pose estimate (the simulator's estimator); nullptr: the robot's own wheel
  // odometry fused with the IMU's yaw rate.
  hal::PoseSource* pose_source = nullptr;
  core::Pose2 start{};
  double min_x = -20, min_y = -20, max_x = 20, max_y = 20;  // the area the maps cover, m
};

// The tasks a backend may act on after the assembly built them (simulated faults).
struct AssemblyTargets {
  EventLog* events = nullptr;
  NavTask* nav = nullptr;
  DriveTask* drive = nullptr;
  hal::WheelDrives* drives = nullptr;  // the master on devices().can (its receive filters)
  PoseMailbox* pose = nullptr;         // the operator's pose on a prior map (none: no map)
};

class Backend {
 public:
  virtual ~Backend() = default;
  [[nodiscard]] virtual const char* name() const = 0;
  // The backend's own objects (devices, drivers), for the memory table.
  [[nodiscard]] virtual std::size_t object_bytes() const = 0;
  // Builds every device the robot file names; false with the device named in `error`.
  [[nodiscard]] virtual bool open(core::Arena& arena, ErrorText& error) = 0;
  [[nodiscard]] const RobotDevices& devices() const { return devices_; }
  // After the tasks exist and the drive master is on the bus.
  [[nodiscard]] virtual bool connect(const AssemblyTargets& targets, ErrorText& error) = 0;
  // Lockstep: the backend's simulated clock, stepped by the scheduler; nullptr: real time only.
  [[nodiscard]] virtual hal::Clock* lockstep_clock() { return nullptr; }
  // Real time: called just before the rate groups start, and after they stopped.
  virtual void start(core::TimeNs mission_t0) { (void)mission_t0; }
  virtual void stop() {}
  // The backend's own counters for report.json (the Linux drivers', the simulated bus').
  virtual void write_report(JsonWriter& j) const { (void)j; }
  // Why a device named in RobotDevices has delivered nothing (its driver's last error).
  virtual void describe(const char* device, char* text, std::size_t size) const {
    (void)device;
    if (size > 0) text[0] = '\0';
  }
  virtual void close() {}
  // Scoring only (the report and map.png): the simulator, or nullptr on real devices.
  [[nodiscard]] virtual const SimBackend* sim() const { return nullptr; }

 protected:
  RobotDevices devices_;
};

}  // namespace strider::app
