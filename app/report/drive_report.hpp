#pragma once
// The drive's counters in a report (the mission's and drive-test's alike).
#include "drive_setup.hpp"
#include "json_writer.hpp"
#include "strider/nav/safety_chain.hpp"

namespace strider::app {

// The safety chain's end state and counters (inside the report's "safety" object).
inline void write_chain_counters(JsonWriter& j, const nav::SafetyChain& chain) {
  j.field("state", nav::safety_state_name(chain.state()));
  j.begin_object("stops");
  for (int k = 1; k < nav::kStopCauseCount; ++k) {
    const auto cause = static_cast<nav::StopCause>(k);
    j.field(nav::stop_cause_name(cause), chain.stops(cause));
  }
  j.end_object();
  j.field("enables", chain.enables());
  j.field("enables_refused", chain.enables_refused());
}

inline void write_protocol_counters(JsonWriter& j, const DriveMasters& masters,
                                    const hal::WheelDrives& active) {
  // The counters both masters keep, under the same names.
  auto common = [&j](const auto& c) {
    j.field("frames_received", c.frames_rx);
    j.field("tx_failures", c.tx_failures);
    j.field("heartbeat_losses", c.heartbeat_losses);
    j.field("transition_timeouts", c.transition_timeouts);
    j.field("quick_stops", c.quick_stops);
    j.field("estop_frames", c.estop_frames.load());
    j.field("malformed", c.malformed);
    j.field("ignored", c.ignored);
    j.field("unexpected", c.unexpected);
  };
  if (&active == &masters.cia402) {
    const hal::canopen::MasterCounters& c = masters.cia402.counters();
    j.begin_object("canopen");
    common(c);
    j.field("sdo_timeouts", c.sdo_timeouts);
    j.field("sdo_aborts", c.sdo_aborts);
    j.field("sdo_mismatched", c.sdo_mismatched);
    j.field("emcy", c.emcy);
    j.field("boots", c.boots);
    j.field("nmt_restarts", c.nmt_restarts);
    j.field("fault_resets", c.fault_resets);
    j.end_object();
    return;
  }
  const hal::odrive::OdriveCounters& c = masters.odrive.counters();
  j.begin_object("odrive");
  common(c);
  j.field("axis_errors", c.axis_errors);
  j.field("unexpected_idle", c.unexpected_idle);
  j.field("clear_errors", c.clear_errors);
  j.end_object();
}

}  // namespace strider::app
