// The same Clock contract, checked against every backend.
#include <gtest/gtest.h>

#include <memory>

#include "strider/hal/linux/linux_clock.hpp"
#include "strider/hal/sim/sim_clock.hpp"

namespace strider::hal {
namespace {

using core::from_ms;

class ClockConformance : public ::testing::TestWithParam<const char*> {
 protected:
  void SetUp() override {
    if (std::string(GetParam()) == "linux") {
      clock_ = std::make_unique<linux_backend::LinuxClock>();
    } else {
      clock_ = std::make_unique<sim::SimClock>(from_ms(1000));
    }
  }
  std::unique_ptr<Clock> clock_;
};

TEST_P(ClockConformance, IsMonotonic) {
  TimeNs last = clock_->now();
  for (int i = 0; i < 1000; ++i) {
    const TimeNs t = clock_->now();
    EXPECT_GE(t, last);
    last = t;
  }
}

TEST_P(ClockConformance, SleepsUntilAnAbsoluteDeadline) {
  const TimeNs deadline = clock_->now() + from_ms(3);
  clock_->sleep_until(deadline);
  EXPECT_GE(clock_->now(), deadline);
}

TEST_P(ClockConformance, PastDeadlineReturnsAtOnce) {
  const TimeNs before = clock_->now();
  clock_->sleep_until(before - from_ms(50));
  // No time goes backwards and no sleep happens (1 s is far above any scheduling noise).
  EXPECT_GE(clock_->now(), before);
  EXPECT_LT(clock_->now() - before, from_ms(1000));
}

INSTANTIATE_TEST_SUITE_P(Backends, ClockConformance, ::testing::Values("linux", "sim"));

}  // namespace
}  // namespace strider::hal
