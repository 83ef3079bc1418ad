#pragma once
// The last gate before the drive: every velocity command passes explicit speed, acceleration
// and jerk limits, and a command older than the timeout decays to a stop. None of the limits
// may be unlimited: the robot file must give each (config validation refuses zero or none).
#include "strider/core/time.hpp"

namespace strider::nav {

struct VelocityLimits {
  double max_linear = 0.7;         // m/s
  double max_angular = 2.0;        // rad/s
  double max_linear_accel = 0.8;   // m/s^2
  double max_angular_accel = 3.0;  // rad/s^2
  double max_linear_jerk = 4.0;    // m/s^3
  double max_angular_jerk = 15.0;  // rad/s^3
  core::TimeNs command_timeout = 300 * core::kNsPerMs;
};

struct VelocityCommand {
  double linear = 0.0;   // m/s
  double angular = 0.0;  // rad/s
};

class CommandLimiter {
 public:
  explicit CommandLimiter(const VelocityLimits& limits) : limits_(limits) {}

  void set_target(const VelocityCommand& target, core::TimeNs stamp) {
    target_ = target;
    target_stamp_ = stamp;
    has_target_ = true;
  }

  // Advances the output to `now`: target clamped to the limits, zero when stale or when a stop
  // is requested, slew-limited by the accelerations.
  VelocityCommand update(core::TimeNs now, bool stop_requested);

  [[nodiscard]] bool timed_out() const { return timed_out_; }
  // Whether the target is older than the timeout at `now` (before update() is called).
  [[nodiscard]] bool stale(core::TimeNs now) const {
    return !has_target_ || now - target_stamp_ > limits_.command_timeout;
  }
  [[nodiscard]] const VelocityCommand& output() const { return output_; }
  // The output's current rate of change (m/s^2, rad/s^2), bounded by the jerk limits.
  [[nodiscard]] const VelocityCommand& acceleration() const { return accel_; }
  // Zero output and acceleration at once: the drives were stopped underneath (quick stop).
  void reset() {
    output_ = {};
    accel_ = {};
  }
  [[nodiscard]] const VelocityLimits& limits() const { return limits_; }

 private:
  VelocityLimits limits_;
  VelocityCommand target_{};
  VelocityCommand output_{};
  VelocityCommand accel_{};
  core::TimeNs target_stamp_ = 0;
  core::TimeNs last_update_ = 0;
  bool has_target_ = false;
  bool has_updated_ = false;
  bool timed_out_ = true;
};

}  // namespace strider::nav
