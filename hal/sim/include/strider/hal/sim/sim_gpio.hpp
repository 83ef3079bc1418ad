#pragma once
// Simulated digital lines. A test (or the simulated world) sets an input's level; each change
// becomes a timestamped edge in a fixed ring. fail() makes the line unreadable, as when a GPIO
// chip vanishes. Lines may be set by the simulation's thread and read by a task's thread in
// real-time mode: levels are atomics and a short spin lock guards the edge ring.
#include <atomic>
#include <cstddef>

#include "strider/core/arena.hpp"
#include "strider/core/ring_buffer.hpp"
#include "strider/hal/clock.hpp"
#include "strider/hal/gpio.hpp"

namespace strider::hal::sim {

class SimGpioInput final : public GpioInput {
 public:
  SimGpioInput(const Clock& clock, bool initial_active) : clock_(clock), active_(initial_active) {}
  [[nodiscard]] bool init(core::Arena& arena, std::size_t edge_capacity) {
    return edges_.init(arena, edge_capacity);
  }
  void set(bool active);
  void fail(bool failed) { failed_.store(failed, std::memory_order_relaxed); }

  [[nodiscard]] core::Status read_level(bool& active) override;
  [[nodiscard]] core::Status read_edge(GpioEdge& edge) override;
  [[nodiscard]] std::uint64_t edges_lost() const { return edges_lost_; }

 private:
  const Clock& clock_;
  void lock() {
    while (lock_.test_and_set(std::memory_order_acquire)) {
    }
  }
  void unlock() { lock_.clear(std::memory_order_release); }
  core::RingBuffer<GpioEdge> edges_;
  std::atomic<bool> active_;
  std::atomic<bool> failed_{false};
  std::atomic_flag lock_ = ATOMIC_FLAG_INIT;
  std::uint64_t edges_lost_ = 0;
};

class SimGpioOutput final : public GpioOutput {
 public:
  [[nodiscard]] core::Status write(bool active) override {
    if (failed_.load(std::memory_order_relaxed)) {
      return {core::StatusCode::kIoError, "simulated GPIO line failed"};
    }
    value_.store(active, std::memory_order_relaxed);
    return core::Status::ok();
  }
  [[nodiscard]] bool last_written() const override {
    return value_.load(std::memory_order_relaxed);
  }
  void fail(bool failed) { failed_.store(failed, std::memory_order_relaxed); }

 private:
  std::atomic<bool> value_{false};
  std::atomic<bool> failed_{false};
};

}  // namespace strider::hal::sim
