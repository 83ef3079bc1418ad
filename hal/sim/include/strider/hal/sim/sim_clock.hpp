#pragma once
#include "strider/hal/clock.hpp"

namespace strider::hal::sim {

// Simulated time. Nothing else advances it: sleeping jumps to the deadline, which is what
// makes lockstep runs deterministic and as fast as the host allows.
class SimClock final : public Clock {
 public:
  explicit SimClock(TimeNs start = 0) : now_(start) {}
  [[nodiscard]] TimeNs now() const override { return now_; }
  void sleep_until(TimeNs deadline) override {
    if (deadline > now_) now_ = deadline;
  }
  void advance(TimeNs dt) { now_ += dt; }

 private:
  TimeNs now_;
};

}  // namespace strider::hal::sim
