#pragma once
// Private to the structure detector and map: angles of walls and flights.
#include <algorithm>
#include <cmath>

namespace strider::perception::detail {

inline constexpr double kPi = 3.14159265358979323846;

// Into (-pi, pi].
inline double wrap_pi(double a) {
  while (a > kPi) a -= 2.0 * kPi;
  while (a <= -kPi) a += 2.0 * kPi;
  return a;
}

// |a - b| for directions modulo pi (doors have no front or back).
inline double axis_diff(double a, double b) {
  double d = std::fmod(std::fabs(a - b), kPi);
  return std::min(d, kPi - d);
}

}  // namespace strider::perception::detail
