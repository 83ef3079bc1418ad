#pragma once
#include "strider/hal/clock.hpp"

namespace strider::hal::linux_backend {

// CLOCK_MONOTONIC; sleeps to absolute deadlines so periodic loops do not drift.
class LinuxClock final : public Clock {
 public:
  [[nodiscard]] TimeNs now() const override;
  void sleep_until(TimeNs deadline) override;
};

}  // namespace strider::hal::linux_backend
