#pragma once
// Private to the structure detector and map: angles of walls and flights.
#include <algorithm>
#include <cmath>

namespace strider::perception::detail {

inline constexpr double kPi = 3.14159265358979323846;

// Into (-pi, pi]; NaN for a non-finite angle (core::wrap_angle says why not a loop).
inline double wrap_pi(double a) {
  if (a > -kPi && a <= kPi) return a;
  const double r = std::remainder(a, 2.0 * kPi);
  return r <= -kPi ? r + 2.0 * kPi : r;
}

// |a - b| for directions modulo pi (doors have no front or back).
inline double axis_diff(double a, double b) {
  double d = std::fmod(std::fabs(a - b), kPi);
  return std::min(d, kPi - d);
}

}  // namespace strider::perception::detail
