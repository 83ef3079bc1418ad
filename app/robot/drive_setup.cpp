#include "drive_setup.hpp"

#include <cmath>

namespace strider::app {

DriveLayout drive_layout(const RobotConfig& rc) {
  const DrivesConfig& dc = rc.drives;
  DriveLayout l;
  l.odrive = dc.protocol == "odrive";
  // ODrive reports motor turns: its native unit per wheel radian is the gear ratio / 2 pi.
  l.native_per_rad = l.odrive ? dc.gear_ratio / (2.0 * M_PI) : dc.counts_per_rad();
  for (int side = 0; side < 2; ++side) {
    for (std::uint8_t node : side == 0 ? dc.left : dc.right) {
      if (l.count == DriveLayout::kMax) return l;
      const int dir = side == 1 && dc.invert_right ? -1 : 1;
      l.cia402[l.count] = {node, dc.counts_per_rad(), dir};
      l.axes[l.count] = {node, l.native_per_rad, dir};
      l.left[l.count] = side == 0;
      ++l.count;
    }
  }
  return l;
}

hal::WheelDrives* init_drive_master(DriveMasters& m, hal::CanBus& bus, const RobotConfig& rc,
                                    const DriveLayout& layout, ErrorText& error) {
  const DrivesConfig& dc = rc.drives;
  if (layout.odrive) {
    hal::odrive::OdriveConfig oc;
    oc.heartbeat_timeout = core::from_seconds(dc.heartbeat_timeout_s);
    oc.transition_timeout = core::from_seconds(dc.transition_timeout_s);
    const core::Status s = m.odrive.init(bus, {layout.axes, layout.count}, oc);
    if (!s.is_ok()) {
      error.set("init: ODrive master: %s", s.message());
      return nullptr;
    }
    return &m.odrive;
  }
  const double counts_per_rad = dc.counts_per_rad();
  hal::canopen::MasterConfig mc;
  mc.host_node_id = dc.host_node_id;
  mc.host_heartbeat_period = core::from_seconds(dc.heartbeat_period_s);
  mc.drive_heartbeat_ms = static_cast<std::uint16_t>(std::lround(dc.heartbeat_period_s * 1000.0));
  mc.drive_heartbeat_timeout = core::from_seconds(dc.heartbeat_timeout_s);
  mc.host_heartbeat_timeout_ms =
      static_cast<std::uint16_t>(std::lround(dc.heartbeat_timeout_s * 1000.0));
  mc.transition_timeout = core::from_seconds(dc.transition_timeout_s);
  mc.mode = dc.mode;
  mc.sync = dc.sync;
  // Ramp at 1.5 times the base's own acceleration limit so the limiter stays in charge.
  mc.profile_accel = static_cast<std::uint32_t>(
      std::lround(1.5 * rc.base.limits.max_linear_accel / rc.base.wheel_radius * counts_per_rad));
  mc.quick_stop_decel =
      static_cast<std::uint32_t>(std::lround(dc.quick_stop_decel * counts_per_rad));
  const core::Status s = m.cia402.init(bus, {layout.cia402, layout.count}, mc);
  if (!s.is_ok()) {
    error.set("init: CANopen master: %s", s.message());
    return nullptr;
  }
  return &m.cia402;
}

}  // namespace strider::app
