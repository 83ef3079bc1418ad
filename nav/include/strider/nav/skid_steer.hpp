#pragma once
// Skid-steer (and differential) kinematics. A skid-steer base turns about a wider effective
// track than its wheels' spacing because the wheels slip sideways: track x skid multiplier.
#include <cmath>
#include <cstddef>

#include "strider/core/geometry.hpp"
#include "strider/nav/command_limiter.hpp"

namespace strider::nav {

struct SkidSteer {
  double wheel_radius = 0.11;    // m
  double effective_track = 0.6;  // m
  double max_wheel_speed = 7.0;  // rad/s: the drives' limit

  struct Wheels {
    double left = 0.0, right = 0.0;  // rad/s
  };

  // Wheel speeds for a body command; when a wheel would exceed its limit both are scaled
  // together so the path's curvature is kept.
  [[nodiscard]] Wheels inverse(const VelocityCommand& c) const {
    Wheels w{(c.linear - 0.5 * c.angular * effective_track) / wheel_radius,
             (c.linear + 0.5 * c.angular * effective_track) / wheel_radius};
    const double peak = std::fmax(std::fabs(w.left), std::fabs(w.right));
    if (peak > max_wheel_speed) {
      const double k = max_wheel_speed / peak;
      w.left *= k;
      w.right *= k;
    }
    return w;
  }

  [[nodiscard]] VelocityCommand forward(const Wheels& w) const {
    const double vl = w.left * wheel_radius, vr = w.right * wheel_radius;
    return {0.5 * (vl + vr), (vr - vl) / effective_track};
  }
};

// Integrates wheel odometry (midpoint rule) from wheel speeds measured over dt.
inline void integrate_odometry(core::Pose2& pose, const VelocityCommand& v, double dt) {
  const double mid = pose.yaw + 0.5 * v.angular * dt;
  pose.x += v.linear * dt * std::cos(mid);
  pose.y += v.linear * dt * std::sin(mid);
  pose.yaw = std::remainder(pose.yaw + v.angular * dt, 2.0 * M_PI);
}

}  // namespace strider::nav
