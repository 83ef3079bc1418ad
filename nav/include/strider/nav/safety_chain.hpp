#pragma once
// The drive's safety chain: the one place that decides whether the wheels may turn. Pure logic
// on the control cycle's inputs, so every transition is unit-tested without devices.
//   waiting  -> no motion until every drive is operational and the e-stop released
//   disabled -> drives ready without torque; motion needs an explicit enable
//   enabled  -> commands pass (through the limiter); a command timeout or a stale sensor
//               decelerates to zero at the limits and resumes when fresh data comes (a
//               "soft stop": nothing failed, the planner or a sensor is merely late)
//   safe stop (latched) -> e-stop, CAN bus-off, a drive's heartbeat lost, a drive fault, the
//               control rate group slipping, an operator's stop: quick stop on every drive. Leaving
//               it needs the cause gone and then an explicit enable; an enable while a cause is
//               present is refused and counted.
#include <cstdint>

#include "strider/core/time.hpp"
#include "strider/hal/wheel_drives.hpp"

namespace strider::nav {

enum class StopCause : std::uint8_t {
  kNone,
  kEstop,           // e-stop pressed, or its line unreadable
  kBusOff,          // CAN bus-off (or the interface down)
  kHeartbeatLost,   // a drive's heartbeat went silent
  kDriveFault,      // a drive reports a fault, or failed its configuration after start-up
  kControlSlip,     // the control rate group missed its deadlines
  kOperatorStop,    // an operator's stop (`strider ctl stop`)
  kCommandTimeout,  // soft: no fresh velocity command
  kSensorStale,     // soft: a perception sensor stopped delivering
};
inline constexpr int kStopCauseCount = 9;
[[nodiscard]] const char* stop_cause_name(StopCause c);
// Quick-stop causes latch; soft ones only decelerate.
[[nodiscard]] constexpr bool latches(StopCause c) {
  return c != StopCause::kNone && c != StopCause::kCommandTimeout && c != StopCause::kSensorStale;
}

enum class SafetyState : std::uint8_t { kWaiting, kDisabled, kEnabled, kSafeStop };
[[nodiscard]] const char* safety_state_name(SafetyState s);

struct SafetyInputs {
  bool estop = true;  // pressed or unreadable (fail-safe default)
  bool bus_off = false;
  bool heartbeat_lost = false;  // some drive
  bool drive_fault = false;     // some drive
  bool control_slip = false;    // the slip limit was exceeded
  bool operator_stop = false;   // one operator's stop request (latches like a press)
  bool drives_ready = false;    // every drive configured and healthy (torque or not)
  bool drives_enabled = false;  // every drive producing torque with fresh feedback
  bool wheels_stopped = false;  // every wheel at rest (or the quick-stop time is over)
  bool command_timed_out = true;
  bool sensor_stale = false;
  bool enable_request = false;  // one explicit enable (an operator's press, a mission step)
};

struct SafetyDecision {
  hal::DriveRequest request = hal::DriveRequest::kDisable;
  bool hold = true;  // command zero through the limiter (decelerate)
  StopCause cause = StopCause::kNone;
};

class SafetyChain {
 public:
  struct Transition {
    core::TimeNs at = 0;
    SafetyState from = SafetyState::kWaiting, to = SafetyState::kWaiting;
    StopCause cause = StopCause::kNone;
  };

  SafetyDecision update(core::TimeNs now, const SafetyInputs& in);

  [[nodiscard]] SafetyState state() const { return state_; }
  [[nodiscard]] StopCause cause() const { return cause_; }      // latched or soft
  [[nodiscard]] StopCause soft_cause() const { return soft_; }  // soft stop in force
  // Stops begun per cause (latched and soft alike).
  [[nodiscard]] std::uint64_t stops(StopCause c) const { return stops_[static_cast<int>(c)]; }
  [[nodiscard]] std::uint64_t enables() const { return enables_; }
  [[nodiscard]] std::uint64_t enables_refused() const { return refused_; }
  // Set when the last update changed the state or the soft cause (for the event log).
  [[nodiscard]] bool changed() const { return changed_; }
  [[nodiscard]] const Transition& last() const { return last_; }

 private:
  static StopCause latched_cause(const SafetyInputs& in);
  void go(core::TimeNs now, SafetyState to, StopCause cause);

  SafetyState state_ = SafetyState::kWaiting;
  StopCause cause_ = StopCause::kNone;
  StopCause soft_ = StopCause::kNone;
  std::uint64_t stops_[kStopCauseCount] = {};
  std::uint64_t enables_ = 0;
  std::uint64_t refused_ = 0;
  bool changed_ = false;
  Transition last_{};
};

}  // namespace strider::nav
