#pragma once
// A pseudo-terminal pair in raw mode: the device end (master) for a simulated sensor, the slave
// path for the driver that reads it as a tty (the wire simulation, `strider sim-sensor`).
#include <cstddef>
#include <cstdint>
#include <string>

namespace strider::hal::linux_backend {

struct PtyPair {
  int master = -1;
  int watch = -1;  // a second, never-read handle on the slave: poll() tells when bytes arrived,
                   // and the pty never hangs up between two openings of the driver
  std::string slave;
  [[nodiscard]] bool open(std::string& error);
  void close();
  // Writes device bytes and waits (at most 20 ms) until the slave can read them, so a lockstep
  // run sees them in the same simulated millisecond. False when the slave's buffer is full.
  bool write(const std::uint8_t* data, std::size_t n);
  std::size_t read(std::uint8_t* data, std::size_t cap);  // host commands
  PtyPair() = default;
  PtyPair(const PtyPair&) = delete;
  PtyPair& operator=(const PtyPair&) = delete;
  ~PtyPair() { close(); }
};

}  // namespace strider::hal::linux_backend
