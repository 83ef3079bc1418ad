#pragma once
// Classic CAN (11/29-bit ids, up to 8 data bytes), as SocketCAN exposes it.
#include <cstdint>

#include "strider/core/status.hpp"
#include "strider/core/time.hpp"

namespace strider::hal {

struct CanFrame {
  static constexpr std::uint8_t kExtended = 1U << 0;
  static constexpr std::uint8_t kRemote = 1U << 1;
  static constexpr std::uint8_t kError = 1U << 2;

  std::uint32_t id = 0;  // 11 or 29 bits
  std::uint8_t dlc = 0;  // 0..8
  std::uint8_t flags = 0;
  std::uint8_t data[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  core::TimeNs stamp = 0;  // receive time (kernel timestamp on Linux)
};

enum class CanBusState : std::uint8_t {
  kErrorActive,
  kErrorWarning,
  kErrorPassive,
  kBusOff,
  kDown
};

struct CanErrorCounters {
  std::uint32_t tx_errors = 0;  // controller TEC
  std::uint32_t rx_errors = 0;  // controller REC
  std::uint64_t bus_off = 0;
  std::uint64_t tx_dropped = 0;  // send refused (queue full)
  std::uint64_t rx_overruns = 0;
};

class CanBus {
 public:
  virtual ~CanBus() = default;
  // Non-blocking; kCapacityExceeded when the transmit queue is full.
  [[nodiscard]] virtual core::Status send(const CanFrame& frame) = 0;
  // Non-blocking; kNoData when nothing is pending.
  [[nodiscard]] virtual core::Status receive(CanFrame& frame) = 0;
  [[nodiscard]] virtual CanBusState state() const = 0;
  [[nodiscard]] virtual CanErrorCounters counters() const = 0;
};

}  // namespace strider::hal
