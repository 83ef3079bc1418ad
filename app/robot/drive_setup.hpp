#pragma once
// From the robot file's drives block to a running motor driver: the axis layout (node ids,
// units, mirrored motors) and the CiA 402 or ODrive master on a bus. Shared by the simulated
// mission and `strider drive-test` (real SocketCAN), so both run exactly the same stack.
#include <cstddef>

#include "strider/app/config.hpp"
#include "strider/app/scheduler.hpp"
#include "strider/hal/canopen/cia402_master.hpp"
#include "strider/hal/odrive/odrive_master.hpp"

namespace strider::app {

struct DriveLayout {
  static constexpr std::size_t kMax = hal::canopen::Cia402Master::kMaxDrives;
  std::size_t count = 0;
  bool odrive = false;
  double native_per_rad = 1.0;  // controller units (counts, motor turns) per wheel radian
  hal::canopen::DriveSpec cia402[kMax];
  hal::odrive::AxisSpec axes[kMax];
  bool left[kMax] = {};
};
[[nodiscard]] DriveLayout drive_layout(const RobotConfig& rc);

// Either protocol's master, in place.
struct DriveMasters {
  hal::canopen::Cia402Master cia402;
  hal::odrive::OdriveMaster odrive;
};
// Initialises the master the robot file names on `bus`; nullptr and the error on failure.
[[nodiscard]] hal::WheelDrives* init_drive_master(DriveMasters& m, hal::CanBus& bus,
                                                  const RobotConfig& rc, const DriveLayout& layout,
                                                  ErrorText& error);

}  // namespace strider::app
