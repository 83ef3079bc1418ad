#pragma once
// Simulated digital lines. A test (or the simulated world) sets an input's level; each change
// becomes a timestamped edge in a fixed ring. fail() makes the line unreadable, as when a GPIO
// chip vanishes.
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
  void fail(bool failed) { failed_ = failed; }

  [[nodiscard]] core::Status read_level(bool& active) override;
  [[nodiscard]] core::Status read_edge(GpioEdge& edge) override;
  [[nodiscard]] std::uint64_t edges_lost() const { return edges_lost_; }

 private:
  const Clock& clock_;
  core::RingBuffer<GpioEdge> edges_;
  bool active_;
  bool failed_ = false;
  std::uint64_t edges_lost_ = 0;
};

class SimGpioOutput final : public GpioOutput {
 public:
  [[nodiscard]] core::Status write(bool active) override {
    if (failed_) return {core::StatusCode::kIoError, "simulated GPIO line failed"};
    value_ = active;
    return core::Status::ok();
  }
  [[nodiscard]] bool last_written() const override { return value_; }
  void fail(bool failed) { failed_ = failed; }

 private:
  bool value_ = false;
  bool failed_ = false;
};

}  // namespace strider::hal::sim
