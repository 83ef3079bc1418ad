#pragma once
// A byte link to a sensor (serial tty, TCP, UDP, a libusb bulk pair, or a simulation's pty): the
// protocol drivers above it own framing, time and reconnection; the link only moves bytes.
#include <cstddef>
#include <cstdint>
#include <span>

#include "strider/core/status.hpp"

namespace strider::hal {

class ByteStream {
 public:
  virtual ~ByteStream() = default;
  // Opens (or reopens) the link; the error message names what failed.
  [[nodiscard]] virtual core::Status open() = 0;
  virtual void close() = 0;
  [[nodiscard]] virtual bool is_open() const = 0;
  // Never blocks: reads what has arrived (n = 0 when nothing). An error means the link is lost
  // (device unplugged, peer closed): the driver closes it and reopens with back-off.
  [[nodiscard]] virtual core::Status read(std::span<std::uint8_t> buf, std::size_t& n) = 0;
  // Writes all of `bytes` or fails (commands are short; a full link is an error).
  [[nodiscard]] virtual core::Status write(std::span<const std::uint8_t> bytes) = 0;
  // Drops whatever the link has buffered in either direction (a stale stream).
  virtual void flush() {}
};

}  // namespace strider::hal
