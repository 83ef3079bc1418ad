#pragma once
#include "strider/hal/clock.hpp"

namespace strider::hal::sim {

// Simulated time. Nothing else advances it: sleeping jumps to the deadline, which is what
// makes lockstep runs deterministic and as fast as the host allows. The simulation's physics
// (the plant) registers as the stepper: sleeping to a deadline first runs every physics step
// due before it, each with the clock reading that step's time.
class SimClock final : public Clock {
 public:
  class Stepper {
   public:
    virtual ~Stepper() = default;
    virtual void step(TimeNs now) = 0;
  };

  explicit SimClock(TimeNs start = 0) : now_(start) {}
  [[nodiscard]] TimeNs now() const override { return now_; }
  void sleep_until(TimeNs deadline) override {
    while (stepper_ != nullptr && next_step_ <= deadline) {
      now_ = next_step_;
      stepper_->step(now_);
      next_step_ += step_period_;
    }
    if (deadline > now_) now_ = deadline;
  }
  void advance(TimeNs dt) { sleep_until(now_ + dt); }
  // Physics steps at now + k * period from here on.
  void set_stepper(Stepper* s, TimeNs period) {
    stepper_ = s;
    step_period_ = period;
    next_step_ = now_ + period;
  }

 private:
  TimeNs now_;
  Stepper* stepper_ = nullptr;
  TimeNs step_period_ = 0;
  TimeNs next_step_ = 0;
};

}  // namespace strider::hal::sim
