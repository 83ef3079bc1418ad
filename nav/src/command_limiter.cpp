#include "strider/nav/command_limiter.hpp"

#include <algorithm>
#include <cmath>

namespace strider::nav {

namespace {
double clamp_abs(double v, double limit) {
  return std::clamp(v, -limit, limit);
}
// One axis of a jerk-limited ramp: the acceleration moves toward what reaches `to` soonest
// without overshoot (the braking distance at the jerk limit is accounted for), bounded by
// the acceleration limit, and changes at most jerk * dt per step.
double ramp(double from, double to, double& accel, double max_accel, double max_jerk,
            double max_speed, double dt) {
  if (dt <= 0.0) return from;
  const double err = to - from;
  // Largest acceleration toward the target that can still be brought to zero at the jerk
  // limit by the time the error is gone: a^2 / (2 j) <= |err|.
  const double a_stop = std::sqrt(2.0 * max_jerk * std::fabs(err));
  double want = std::copysign(std::min(max_accel, a_stop), err);
  // The same bound against the speed limit on either side, so that even a reversal that the
  // jerk limit makes slow does not carry the speed past it.
  const double a_hi = std::sqrt(2.0 * max_jerk * std::max(0.0, max_speed - from));
  const double a_lo = -std::sqrt(2.0 * max_jerk * std::max(0.0, max_speed + from));
  want = std::clamp(want, a_lo, a_hi);
  const double da = max_jerk * dt;
  accel = std::clamp(want, accel - da, accel + da);
  double next = from + accel * dt;
  if (std::fabs(next) > max_speed) {
    // Never past the limit, even at the cost of the jerk bound (one step at most).
    next = std::copysign(max_speed, next);
    accel = (next - from) / dt;
  }
  // Land on the target instead of dithering around it.
  if ((err >= 0.0 && next >= to) || (err <= 0.0 && next <= to)) {
    next = to;
    accel = 0.0;
  }
  return next;
}
}  // namespace

VelocityCommand CommandLimiter::update(core::TimeNs now, bool stop_requested) {
  const double dt = has_updated_ ? core::to_seconds(now - last_update_) : 0.0;
  last_update_ = now;
  has_updated_ = true;

  timed_out_ = !has_target_ || now - target_stamp_ > limits_.command_timeout;
  VelocityCommand want{};
  if (!timed_out_ && !stop_requested) {
    want.linear = clamp_abs(target_.linear, limits_.max_linear);
    want.angular = clamp_abs(target_.angular, limits_.max_angular);
  }
  output_.linear = ramp(output_.linear, want.linear, accel_.linear, limits_.max_linear_accel,
                        limits_.max_linear_jerk, limits_.max_linear, dt);
  output_.angular = ramp(output_.angular, want.angular, accel_.angular, limits_.max_angular_accel,
                         limits_.max_angular_jerk, limits_.max_angular, dt);
  return output_;
}

}  // namespace strider::nav
