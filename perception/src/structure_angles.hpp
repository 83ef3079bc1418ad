#pragma once
// Private to the structure detector and map: angles of walls and flights.
#include <algorithm>
#include <cmath>

#include "strider/core/geometry.hpp"

namespace strider::perception::detail {

inline constexpr double kPi = 3.14159265358979323846;

// Into (-pi, pi]: core::wrap_angle's [-pi, pi] with -pi taken to pi.
inline double wrap_pi(double a) {
  const double r = core::wrap_angle(a);
  return r <= -kPi ? r + 2.0 * kPi : r;
}

// |a - b| for directions modulo pi (doors have no front or back).
inline double axis_diff(double a, double b) {
  double d = std::fmod(std::fabs(a - b), kPi);
  return std::min(d, kPi - d);
}

}  // namespace strider::perception::detail
