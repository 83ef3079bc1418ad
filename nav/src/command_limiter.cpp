#include "strider/nav/command_limiter.hpp"

#include <algorithm>

namespace strider::nav {

namespace {
double clamp_abs(double v, double limit) {
  return std::clamp(v, -limit, limit);
}
double slew(double from, double to, double max_step) {
  return from + std::clamp(to - from, -max_step, max_step);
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
  const double step_v = limits_.max_linear_accel * std::max(dt, 0.0);
  const double step_w = limits_.max_angular_accel * std::max(dt, 0.0);
  output_.linear = slew(output_.linear, want.linear, step_v);
  output_.angular = slew(output_.angular, want.angular, step_w);
  return output_;
}

}  // namespace strider::nav
