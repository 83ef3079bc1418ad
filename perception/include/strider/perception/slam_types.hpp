#pragma once
// Planar rigid transforms and scan points for 2D localization and SLAM.
#include <cmath>

#include "strider/core/geometry.hpp"

namespace strider::perception {

struct Point2f {
  float x = 0.0F, y = 0.0F;
};

// a * b: b expressed in a's frame, then a.
[[nodiscard]] inline core::Pose2 compose(const core::Pose2& a, const core::Pose2& b) {
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  return {a.x + c * b.x - s * b.y, a.y + s * b.x + c * b.y, core::wrap_angle(a.yaw + b.yaw)};
}

[[nodiscard]] inline core::Pose2 inverse(const core::Pose2& a) {
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  return {-c * a.x - s * a.y, s * a.x - c * a.y, core::wrap_angle(-a.yaw)};
}

// b in a's frame: inverse(a) * b.
[[nodiscard]] inline core::Pose2 between(const core::Pose2& a, const core::Pose2& b) {
  return compose(inverse(a), b);
}

[[nodiscard]] inline bool finite(const core::Pose2& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.yaw);
}

}  // namespace strider::perception
