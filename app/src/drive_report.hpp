#pragma once
// The motor driver's protocol counters in a report (the mission's and drive-test's alike).
#include "drive_setup.hpp"
#include "json_writer.hpp"

namespace strider::app {

inline void write_protocol_counters(JsonWriter& j, const DriveMasters& masters,
                                    const hal::WheelDrives& active) {
  if (&active == &masters.cia402) {
    const hal::canopen::MasterCounters& c = masters.cia402.counters();
    j.begin_object("canopen");
    j.field("frames_received", c.frames_rx);
    j.field("tx_failures", c.tx_failures);
    j.field("sdo_timeouts", c.sdo_timeouts);
    j.field("sdo_aborts", c.sdo_aborts);
    j.field("sdo_mismatched", c.sdo_mismatched);
    j.field("emcy", c.emcy);
    j.field("heartbeat_losses", c.heartbeat_losses);
    j.field("boots", c.boots);
    j.field("nmt_restarts", c.nmt_restarts);
    j.field("transition_timeouts", c.transition_timeouts);
    j.field("fault_resets", c.fault_resets);
    j.field("quick_stops", c.quick_stops);
    j.field("estop_frames", c.estop_frames.load());
    j.field("malformed", c.malformed);
    j.field("ignored", c.ignored);
    j.field("unexpected", c.unexpected);
    j.end_object();
    return;
  }
  const hal::odrive::OdriveCounters& c = masters.odrive.counters();
  j.begin_object("odrive");
  j.field("frames_received", c.frames_rx);
  j.field("tx_failures", c.tx_failures);
  j.field("heartbeat_losses", c.heartbeat_losses);
  j.field("axis_errors", c.axis_errors);
  j.field("unexpected_idle", c.unexpected_idle);
  j.field("transition_timeouts", c.transition_timeouts);
  j.field("clear_errors", c.clear_errors);
  j.field("quick_stops", c.quick_stops);
  j.field("estop_frames", c.estop_frames.load());
  j.field("malformed", c.malformed);
  j.field("ignored", c.ignored);
  j.field("unexpected", c.unexpected);
  j.end_object();
}

}  // namespace strider::app
