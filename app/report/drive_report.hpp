#pragma once
// The drive's counters in a report (the mission's and drive-test's alike).
#include "drive_setup.hpp"
#include "json_writer.hpp"
#include "strider/hal/linux/socket_can.hpp"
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

// A SocketCAN interface's counters (drive-test's report, the real robot's sensors section).
inline void write_socketcan_counters(JsonWriter& j,
                                     const hal::linux_backend::SocketCanCounters& c) {
  j.begin_object("socketcan");
  j.field("rx_frames", c.rx_frames);
  j.field("tx_frames", c.tx_frames);
  j.field("tx_would_block", c.tx_would_block);
  j.field("tx_no_buffers", c.tx_no_buffers);
  j.field("tx_errors", c.tx_errors);
  j.field("rx_ring_full", c.rx_ring_full);
  j.field("kernel_drops", c.kernel_drops);
  j.field("error_frames", c.error_frames);
  j.field("bus_off", c.bus_off);
  j.field("error_warning", c.error_warning);
  j.field("error_passive", c.error_passive);
  j.field("restarted", c.restarted);
  j.field("lost_arbitration", c.lost_arbitration);
  j.field("bus_errors", c.bus_errors);
  j.field("no_ack", c.no_ack);
  j.field("controller_overflow", c.controller_overflow);
  j.field("bad_reads", c.bad_reads);
  j.field("link_down", c.link_down);
  j.field("reopens", c.reopens);
  j.end_object();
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
