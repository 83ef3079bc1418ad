#include "drive_stack.hpp"

#include <algorithm>

#include "task_table.hpp"

namespace strider::app {

bool wire_drive_stack(const RobotConfig& rc, hal::CanBus& bus, hal::GpioInput& estop,
                      hal::GpioOutput& motor_enable, const hal::Clock& clock,
                      const Scheduler& scheduler, const DriveStack& s, ErrorText& error) {
  const DriveLayout layout = drive_layout(rc);
  s.can.bus = &bus;
  s.can.events = &s.events;
  s.can.drives = init_drive_master(s.masters, bus, rc, layout, error);
  if (s.can.drives == nullptr) return false;

  DriveTask& d = s.drive;
  d.kinematics = {rc.base.wheel_radius, rc.base.track_width * rc.base.skid_multiplier,
                  1.2 * rc.base.limits.max_linear / rc.base.wheel_radius};
  std::copy(layout.left, layout.left + layout.count, d.left);
  d.can = &s.can;
  d.estop = &s.estop;
  d.motor_enable = &motor_enable;
  d.events = &s.events;
  d.slip_limit = rc.safety.control_slip_limit;
  d.quick_stop_time = core::from_seconds(rc.safety.quick_stop_time);
  d.control_slips = &scheduler.group_slips(kControl);

  s.estop.input = &estop;
  s.estop.drives = s.can.drives;
  s.estop.events = &s.events;
  s.estop.clock = &clock;
  s.estop.attach_hook();  // the backend's edge thread stops the drives where it has one
  return true;
}

}  // namespace strider::app
