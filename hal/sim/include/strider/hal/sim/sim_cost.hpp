#pragma once
// Host time the simulator spends on its own parts, kept apart from the robot's work: the
// sensor models render inside the robot tasks' driver reads (as a real driver waits on its
// device), so a task's time holds them; the report subtracts them to give the robot's own
// cost. The plant (body, drives, CAN models) steps between scheduler ticks.
#include <atomic>
#include <chrono>
#include <cstdint>

namespace strider::hal::sim {

struct SimCost {
  enum Part : std::uint8_t { kScanners, kSpinningLidar, kRgbd, kPlant, kParts };
  std::atomic<std::uint64_t> ns[kParts] = {};

  // Adds the scope's host time to one part; a null meter measures nothing.
  class Scope {
   public:
    Scope(SimCost* meter, Part part) : meter_(meter), part_(part) {
      if (meter_ != nullptr) t0_ = std::chrono::steady_clock::now();
    }
    ~Scope() {
      if (meter_ == nullptr) return;
      const auto dt = std::chrono::steady_clock::now() - t0_;
      meter_->ns[part_].fetch_add(
          static_cast<std::uint64_t>(
              std::chrono::duration_cast<std::chrono::nanoseconds>(dt).count()),
          std::memory_order_relaxed);
    }
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;

   private:
    SimCost* meter_;
    Part part_;
    std::chrono::steady_clock::time_point t0_{};
  };
};

}  // namespace strider::hal::sim
