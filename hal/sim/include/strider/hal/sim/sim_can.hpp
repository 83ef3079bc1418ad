#pragma once
// A simulated CAN bus: every frame sent by one endpoint is delivered, stamped with the sim
// clock, to the receive ring of every other endpoint. Simulated drives and the host stack
// each own an endpoint. Tests force the bus state (bus-off) to exercise fault handling.
// The wire is shared by the simulated drives' thread and the host stack's thread in real-time
// mode; a short spin lock stands for the bus arbitration (simulation only).
#include <array>
#include <atomic>
#include <cstddef>

#include "strider/core/arena.hpp"
#include "strider/core/ring_buffer.hpp"
#include "strider/hal/can_bus.hpp"
#include "strider/hal/clock.hpp"

namespace strider::hal::sim {

class SimCanNetwork;

class SimCanBus final : public CanBus {
 public:
  [[nodiscard]] core::Status send(const CanFrame& frame) override;
  [[nodiscard]] core::Status receive(CanFrame& frame) override;
  [[nodiscard]] CanBusState state() const override;
  [[nodiscard]] CanErrorCounters counters() const override { return counters_; }

 private:
  friend class SimCanNetwork;
  SimCanNetwork* net_ = nullptr;
  core::RingBuffer<CanFrame> rx_;
  CanErrorCounters counters_{};
};

class SimCanNetwork {
 public:
  static constexpr std::size_t kMaxEndpoints = 16;

  explicit SimCanNetwork(const Clock& clock) : clock_(clock) {}
  // A new endpoint with a receive ring of rx_capacity frames; nullptr when full.
  [[nodiscard]] SimCanBus* attach(core::Arena& arena, std::size_t rx_capacity);
  void set_state(CanBusState s) { state_.store(s, std::memory_order_relaxed); }
  [[nodiscard]] CanBusState state() const { return state_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::uint64_t frames_delivered() const { return delivered_; }

 private:
  friend class SimCanBus;
  core::Status deliver(const SimCanBus* from, const CanFrame& frame);

  const Clock& clock_;
  std::array<SimCanBus, kMaxEndpoints> endpoints_{};
  std::size_t count_ = 0;
  std::atomic<CanBusState> state_{CanBusState::kErrorActive};
  std::uint64_t delivered_ = 0;
  mutable std::atomic_flag lock_ = ATOMIC_FLAG_INIT;
  void lock() const {
    while (lock_.test_and_set(std::memory_order_acquire)) {
    }
  }
  void unlock() const { lock_.clear(std::memory_order_release); }
};

}  // namespace strider::hal::sim
