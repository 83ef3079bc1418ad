// core geometry: angle wrapping on the edge cases a sensor or a fuzzer can hand it.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "strider/core/geometry.hpp"

namespace strider::core {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(WrapAngle, OneTurnOffIsExactAndHugeOrNonFiniteAnglesEnd) {
  EXPECT_EQ(wrap_angle(0.5), 0.5);
  EXPECT_EQ(wrap_angle(kPi), kPi);
  EXPECT_EQ(wrap_angle(-kPi), -kPi);
  // One turn off: the same bits as subtracting (adding) 2 pi once.
  for (const double a : {3.2, 4.0, 7.0, 9.4, -3.2, -7.0, -9.4}) {
    const double once = a > 0 ? a - 2.0 * kPi : a + 2.0 * kPi;
    EXPECT_EQ(wrap_angle(a), once) << a;
  }
  EXPECT_NEAR(wrap_angle(100.0 * kPi + 0.25), 0.25, 1e-12);
  // Finite but far beyond a turn: a 2 pi step no longer changes them, and a loop never ended.
  for (const double a : {1e300, -1e300, 1e20, std::numeric_limits<double>::max()}) {
    const double w = wrap_angle(a);
    EXPECT_TRUE(std::isfinite(w)) << a;
    EXPECT_LE(std::fabs(w), kPi) << a;
  }
  EXPECT_TRUE(std::isnan(wrap_angle(std::numeric_limits<double>::infinity())));
  EXPECT_TRUE(std::isnan(wrap_angle(-std::numeric_limits<double>::infinity())));
  EXPECT_TRUE(std::isnan(wrap_angle(std::numeric_limits<double>::quiet_NaN())));
}

}  // namespace
}  // namespace strider::core
