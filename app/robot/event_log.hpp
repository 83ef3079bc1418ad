#pragma once
// What the robot noticed and did, in order: the evidence for the report's fault reactions.
// Tasks on any rate-group thread record into a fixed array (a slot is claimed with one atomic
// add); the report reads it after the loop has stopped.
#include <atomic>
#include <cstdint>

#include "strider/core/arena.hpp"
#include "strider/core/fixed_vector.hpp"
#include "strider/core/time.hpp"

namespace strider::app {

enum class EventKind : std::uint8_t {
  kSensorStale,      // subject: sensor
  kSensorRecovered,  // subject: sensor
  kMalformedScan,    // subject: sensor; first of a run of scans with impossible ranges
  kPoseJump,         // value: metres of disagreement with wheel odometry
  kRelocalised,      // subject: lost | check; value: metres the estimate moved (prior map)
  kBusOff,
  kBusRecovered,
  kDriveLost,         // value: node id
  kDriveFailed,       // value: node id
  kDriveOperational,  // value: node id
  kEstopPressed,
  kEstopReleased,
  kDriveFault,     // value: node id
  kSafeStop,       // subject: cause; latched quick stop
  kSoftStop,       // subject: cause (command timeout, the stale sensor); decelerating
  kResume,         // the soft stop's cause cleared
  kDrivesReady,    // every drive came up (motion still needs an enable)
  kMotionEnabled,  // an explicit enable was accepted
  kEnableRefused,  // subject: the cause still present
  kRobotAtRest,    // the true speed fell below 2 cm/s (simulation ground truth)
  kRouteDone,
  kGoalReached,     // value: goal index
  kGoalInfeasible,  // subject: why; value: goal index
  kRecovery,        // subject: the behaviour
  kSlowedDown,      // value: queued chunks; the robot slows for perception
  kSpeedRestored,   // perception caught up (subject localization: the check ended)
  kSlowedForCheck,  // the localizer checks its pose after its fit dropped; the robot slows
  kGoalAdded,       // value: goal index (an operator's goal)
  kGoalRefused,     // subject: why
  kGoalsCancelled,  // value: how many goals the operator's cancel ended
  kShutdown,        // SIGINT / SIGTERM: decelerating, then the drives are disabled
};

// The report's name of an event kind.
inline const char* event_name(EventKind k) {
  switch (k) {
    case EventKind::kSensorStale:
      return "sensor_stale";
    case EventKind::kSensorRecovered:
      return "sensor_recovered";
    case EventKind::kMalformedScan:
      return "malformed_scan";
    case EventKind::kPoseJump:
      return "pose_jump";
    case EventKind::kRelocalised:
      return "relocalised";
    case EventKind::kBusOff:
      return "can_bus_off";
    case EventKind::kBusRecovered:
      return "can_bus_recovered";
    case EventKind::kDriveLost:
      return "drive_lost";
    case EventKind::kDriveFailed:
      return "drive_failed";
    case EventKind::kDriveOperational:
      return "drive_operational";
    case EventKind::kEstopPressed:
      return "estop_pressed";
    case EventKind::kEstopReleased:
      return "estop_released";
    case EventKind::kDriveFault:
      return "drive_fault";
    case EventKind::kSafeStop:
      return "safe_stop";
    case EventKind::kSoftStop:
      return "soft_stop";
    case EventKind::kResume:
      return "resume";
    case EventKind::kDrivesReady:
      return "drives_ready";
    case EventKind::kMotionEnabled:
      return "motion_enabled";
    case EventKind::kEnableRefused:
      return "enable_refused";
    case EventKind::kRobotAtRest:
      return "robot_at_rest";
    case EventKind::kRouteDone:
      return "route_done";
    case EventKind::kGoalReached:
      return "goal_reached";
    case EventKind::kGoalInfeasible:
      return "goal_infeasible";
    case EventKind::kRecovery:
      return "recovery";
    case EventKind::kSlowedDown:
      return "slowed_for_perception";
    case EventKind::kSlowedForCheck:
      return "slowed_for_pose_check";
    case EventKind::kSpeedRestored:
      return "speed_restored";
    case EventKind::kGoalAdded:
      return "goal_added";
    case EventKind::kGoalRefused:
      return "goal_refused";
    case EventKind::kGoalsCancelled:
      return "goals_cancelled";
    case EventKind::kShutdown:
      return "shutdown";
  }
  return "?";
}

struct EventRecord {
  core::TimeNs at = 0;
  EventKind kind = EventKind::kSafeStop;
  const char* subject = "";
  double value = 0.0;
};

class EventLog {
 public:
  [[nodiscard]] bool init(core::Arena& arena, std::size_t capacity) {
    return events_.init(arena, capacity) && events_.resize(capacity);
  }
  void record(core::TimeNs at, EventKind kind, const char* subject = "", double value = 0.0) {
    const std::size_t i = next_.fetch_add(1, std::memory_order_relaxed);
    if (i >= events_.size()) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    events_[i] = EventRecord{at, kind, subject, value};
  }
  // Valid once every recording thread has stopped.
  [[nodiscard]] std::size_t size() const {
    const std::size_t n = next_.load(std::memory_order_acquire);
    return n < events_.size() ? n : events_.size();
  }
  [[nodiscard]] const EventRecord& operator[](std::size_t i) const { return events_[i]; }
  [[nodiscard]] std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }

 private:
  core::FixedVector<EventRecord> events_;
  std::atomic<std::size_t> next_{0};
  std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace strider::app
