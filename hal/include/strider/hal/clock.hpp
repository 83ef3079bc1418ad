#pragma once
// Monotonic time source. The Linux backend reads CLOCK_MONOTONIC and sleeps with
// clock_nanosleep(TIMER_ABSTIME); the simulation backend owns simulated time and "sleeping"
// advances it, so every rate group runs in lockstep on it.
#include "strider/core/time.hpp"

namespace strider::hal {

using core::TimeNs;

class Clock {
 public:
  virtual ~Clock() = default;
  [[nodiscard]] virtual TimeNs now() const = 0;
  // Returns at or after the absolute deadline (immediately if it has passed).
  virtual void sleep_until(TimeNs deadline) = 0;
};

}  // namespace strider::hal
