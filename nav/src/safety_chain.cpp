#include "strider/nav/safety_chain.hpp"

namespace strider::nav {

const char* stop_cause_name(StopCause c) {
  switch (c) {
    case StopCause::kNone:
      return "none";
    case StopCause::kEstop:
      return "e-stop";
    case StopCause::kBusOff:
      return "CAN bus off";
    case StopCause::kHeartbeatLost:
      return "drive heartbeat lost";
    case StopCause::kDriveFault:
      return "drive fault";
    case StopCause::kControlSlip:
      return "control rate group slipping";
    case StopCause::kOperatorStop:
      return "operator stop";
    case StopCause::kCommandTimeout:
      return "command timeout";
    case StopCause::kSensorStale:
      return "sensor stale";
  }
  return "?";
}

const char* safety_state_name(SafetyState s) {
  switch (s) {
    case SafetyState::kWaiting:
      return "waiting";
    case SafetyState::kDisabled:
      return "disabled";
    case SafetyState::kEnabled:
      return "enabled";
    case SafetyState::kSafeStop:
      return "safe stop";
  }
  return "?";
}

// In order of precedence: the e-stop first, so the log names the cause a person acted on.
StopCause SafetyChain::latched_cause(const SafetyInputs& in) {
  if (in.estop) return StopCause::kEstop;
  if (in.bus_off) return StopCause::kBusOff;
  if (in.heartbeat_lost) return StopCause::kHeartbeatLost;
  if (in.drive_fault) return StopCause::kDriveFault;
  if (in.control_slip) return StopCause::kControlSlip;
  if (in.operator_stop) return StopCause::kOperatorStop;
  return StopCause::kNone;
}

void SafetyChain::go(core::TimeNs now, SafetyState to, StopCause cause) {
  last_ = Transition{now, state_, to, cause};
  changed_ = true;
  if (to == SafetyState::kSafeStop) ++stops_[static_cast<int>(cause)];
  state_ = to;
  cause_ = cause;
}

SafetyDecision SafetyChain::update(core::TimeNs now, const SafetyInputs& in) {
  changed_ = false;
  const StopCause latched = latched_cause(in);
  switch (state_) {
    case SafetyState::kWaiting:
      // Start-up: nothing may move. Faults here are drives still coming up, not stops.
      if (in.drives_ready && latched == StopCause::kNone) go(now, SafetyState::kDisabled, latched);
      break;
    case SafetyState::kDisabled:
      if (latched != StopCause::kNone) {
        go(now, SafetyState::kSafeStop, latched);
      } else if (in.enable_request) {
        ++enables_;
        go(now, SafetyState::kEnabled, StopCause::kNone);
      }
      break;
    case SafetyState::kEnabled:
      if (latched != StopCause::kNone) go(now, SafetyState::kSafeStop, latched);
      break;
    case SafetyState::kSafeStop:
      if (in.enable_request) {
        if (latched == StopCause::kNone && in.drives_ready) {
          ++enables_;
          go(now, SafetyState::kEnabled, StopCause::kNone);
        } else {
          ++refused_;
        }
      }
      break;
  }

  // Soft stops only matter while enabled; they begin and end on their own.
  StopCause soft = StopCause::kNone;
  if (state_ == SafetyState::kEnabled) {
    if (in.command_timed_out) {
      soft = StopCause::kCommandTimeout;
    } else if (in.sensor_stale) {
      soft = StopCause::kSensorStale;
    }
  }
  if (soft != soft_) {
    if (soft != StopCause::kNone) ++stops_[static_cast<int>(soft)];
    // A state change this cycle is the transition to report (a latched stop ending a soft one).
    if (!changed_) last_ = Transition{now, state_, state_, soft};
    changed_ = true;
    soft_ = soft;
  }

  SafetyDecision d;
  switch (state_) {
    case SafetyState::kWaiting:
      d.request = in.estop ? hal::DriveRequest::kQuickStop : hal::DriveRequest::kDisable;
      break;
    case SafetyState::kDisabled:
      d.request = hal::DriveRequest::kDisable;
      break;
    case SafetyState::kEnabled:
      d.request = hal::DriveRequest::kEnable;
      d.hold = !in.drives_enabled || soft != StopCause::kNone;
      break;
    case SafetyState::kSafeStop:
      // Quick stop until the wheels are at rest; then held without torque, so a drive that
      // faulted can be reset while the robot waits for its operator.
      d.request = in.wheels_stopped ? hal::DriveRequest::kDisable : hal::DriveRequest::kQuickStop;
      if (in.estop) d.request = hal::DriveRequest::kQuickStop;
      break;
  }
  d.cause = state_ == SafetyState::kSafeStop ? cause_ : soft;
  return d;
}

}  // namespace strider::nav
