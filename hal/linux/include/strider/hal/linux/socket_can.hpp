#pragma once
// SocketCAN backend of CanBus: a CAN_RAW socket bound to one interface, kernel receive filters
// for the drives' identifiers, error frames enabled and decoded into the bus state, kernel
// receive timestamps (mapped onto CLOCK_MONOTONIC), non-blocking send, and a receive thread
// that feeds a preallocated lock-free ring. When the interface goes down or vanishes
// (ENETDOWN / ENODEV) the receive thread reopens it with back-off; senders keep the same file
// descriptor number throughout (the new socket is dup2'ed over the old one), so a send never
// lands on an unrelated descriptor.
#include <atomic>
#include <cstdint>
#include <span>
#include <thread>

#include "strider/core/arena.hpp"
#include "strider/core/spsc_ring.hpp"
#include "strider/hal/can_bus.hpp"
#include "strider/hal/wheel_drives.hpp"

namespace strider::hal::linux_backend {

using hal::CanFilter;

// What one SocketCAN error frame (CAN_ERR_FLAG) says, decoded from its class bits and data.
struct CanErrorReport {
  bool bus_off = false;
  bool restarted = false;
  bool warning = false;  // TX or RX error counter above 96
  bool passive = false;  // above 127
  bool active = false;   // back to error active (kernels >= 5.x report it)
  bool lost_arbitration = false;
  bool bus_error = false;  // protocol violation (stuff, form, bit ...)
  bool no_ack = false;
  bool controller_overflow = false;  // RX / TX buffer overflow in the controller
  bool has_counters = false;
  std::uint8_t tx_errors = 0, rx_errors = 0;
};
// id: the raw can_id with CAN_ERR_FLAG; data: the 8 data bytes.
[[nodiscard]] CanErrorReport decode_error_frame(std::uint32_t id, const std::uint8_t* data);
// The bus state after an error report, from the state before it.
[[nodiscard]] CanBusState next_bus_state(CanBusState s, const CanErrorReport& r);

struct SocketCanConfig {
  const char* interface_name = "can0";
  std::span<const CanFilter> filters;  // empty: every frame
  std::size_t rx_capacity = 256;
  core::TimeNs reopen_min = 100 * core::kNsPerMs;  // back-off after a failed reopen
  core::TimeNs reopen_max = 2000 * core::kNsPerMs;
  int rt_priority = 0;  // SCHED_FIFO priority of the receive thread (0: normal scheduling)
};

struct SocketCanCounters {
  std::uint64_t rx_frames = 0;
  std::uint64_t tx_frames = 0;
  std::uint64_t tx_would_block = 0;  // EAGAIN: the socket's send buffer is full
  std::uint64_t tx_no_buffers = 0;   // ENOBUFS: the interface's queue is full
  std::uint64_t tx_errors = 0;       // any other send failure (link down, ...)
  std::uint64_t rx_ring_full = 0;    // received but the ring was full: dropped
  std::uint64_t kernel_drops = 0;    // SO_RXQ_OVFL: dropped by the kernel, socket queue full
  std::uint64_t error_frames = 0;
  std::uint64_t bus_off = 0;
  std::uint64_t error_warning = 0;
  std::uint64_t error_passive = 0;
  std::uint64_t restarted = 0;
  std::uint64_t lost_arbitration = 0;
  std::uint64_t bus_errors = 0;
  std::uint64_t no_ack = 0;
  std::uint64_t controller_overflow = 0;
  std::uint64_t bad_reads = 0;  // reads that were not one whole classic frame: dropped
  std::uint64_t link_down = 0;  // ENETDOWN / ENODEV seen
  std::uint64_t reopens = 0;    // successful reopen after a loss
};

class SocketCanBus final : public CanBus {
 public:
  SocketCanBus() = default;
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;
  ~SocketCanBus() override { close(); }

  // Allocates the ring from the arena, opens the socket and starts the receive thread. Fails
  // with a message naming what went wrong (no such interface, no CAN support in the kernel).
  [[nodiscard]] core::Status open(core::Arena& arena, const SocketCanConfig& config);
  void close();

  // Thread-safe against the receive thread; one sending thread or several (each write is one
  // whole frame in the kernel).
  [[nodiscard]] core::Status send(const CanFrame& frame) override;
  // Consumer side of the ring: one thread only.
  [[nodiscard]] core::Status receive(CanFrame& frame) override;
  [[nodiscard]] CanBusState state() const override {
    return state_.load(std::memory_order_relaxed);
  }
  [[nodiscard]] CanErrorCounters counters() const override;
  [[nodiscard]] SocketCanCounters detailed() const;
  [[nodiscard]] bool realtime() const { return realtime_; }

 private:
  [[nodiscard]] int open_socket(const char*& why) const;
  void rx_loop();
  void handle_error_frame(std::uint32_t id, const std::uint8_t* data);
  void lost_link();

  struct Counter {
    std::atomic<std::uint64_t> v{0};
    void add(std::uint64_t n = 1) { v.fetch_add(n, std::memory_order_relaxed); }
    [[nodiscard]] std::uint64_t get() const { return v.load(std::memory_order_relaxed); }
  };

  char name_[16] = {};
  CanFilter filters_[64] = {};
  std::size_t filter_count_ = 0;
  core::TimeNs reopen_min_ = 0, reopen_max_ = 0;
  bool realtime_ = false;
  std::atomic<int> fd_{-1};
  std::atomic<bool> running_{false};
  std::atomic<bool> link_ok_{false};
  std::atomic<CanBusState> state_{CanBusState::kDown};
  core::SpscRing<CanFrame> rx_;
  std::thread thread_;
  std::uint32_t last_kernel_drops_ = 0;
  std::atomic<std::uint8_t> tec_{0}, rec_{0};
  Counter rx_frames_, tx_frames_, tx_would_block_, tx_no_buffers_, tx_errors_, rx_ring_full_,
      kernel_drops_, error_frames_, bus_off_, error_warning_, error_passive_, restarted_,
      lost_arbitration_, bus_errors_, no_ack_, controller_overflow_, bad_reads_, link_down_,
      reopens_;
};

}  // namespace strider::hal::linux_backend
