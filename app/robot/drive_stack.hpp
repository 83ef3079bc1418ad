#pragma once
// The drive side of every assembly: the e-stop, CAN and drive tasks on a bus, two lines and a
// clock, whatever backend provides them. The robot program and `strider drive-test` both wire
// their drives here, so a bench test runs exactly the stack a mission runs.
#include "drive_setup.hpp"
#include "event_log.hpp"
#include "strider/app/config.hpp"
#include "strider/app/scheduler.hpp"
#include "tasks.hpp"

namespace strider::app {

struct DriveStack {
  EstopTask& estop;
  CanTask& can;
  DriveTask& drive;
  DriveMasters& masters;
  EventLog& events;
};

// Builds the robot file's drive master on `bus` and wires the three tasks; false with the
// reason. The drive's own options (enable at start, the IMU, the health watch) are the
// caller's.
[[nodiscard]] bool wire_drive_stack(const RobotConfig& rc, hal::CanBus& bus, hal::GpioInput& estop,
                                    hal::GpioOutput& motor_enable, const hal::Clock& clock,
                                    const Scheduler& scheduler, const DriveStack& s,
                                    ErrorText& error);

}  // namespace strider::app
