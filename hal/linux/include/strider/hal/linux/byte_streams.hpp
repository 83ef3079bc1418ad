#pragma once
// Linux byte links for the sensor drivers: a serial tty (termios raw; the USB CDC-ACM models
// ignore the baud rate), a TCP client (Ethernet Hokuyo models) and a UDP peer (MAVLink). All are
// non-blocking, report a vanished device as an error (ENODEV, EIO, a closed peer) so the driver
// reconnects, and keep the path they were given: a /dev/serial/by-id link finds the same device
// again after it re-enumerates under another ttyACM number.
#include <cstdint>
#include <string>

#include "strider/hal/byte_stream.hpp"

namespace strider::hal::linux_backend {

// A pseudo terminal's master end, non-blocking and close-on-exec (posix_openpt takes O_RDWR
// and O_NOCTTY only: qemu-user refuses more, so the rest is set by fcntl); -1 on failure.
[[nodiscard]] int open_pty_master();

class FdStream : public ByteStream {
 public:
  ~FdStream() override;
  FdStream() = default;
  FdStream(const FdStream&) = delete;
  FdStream& operator=(const FdStream&) = delete;
  void close() override;
  [[nodiscard]] bool is_open() const override { return fd_ >= 0; }
  [[nodiscard]] core::Status read(std::span<std::uint8_t> buf, std::size_t& n) override;
  [[nodiscard]] core::Status write(std::span<const std::uint8_t> bytes) override;
  [[nodiscard]] int fd() const { return fd_; }
  // The last system error text (for start-up messages).
  [[nodiscard]] const std::string& error() const { return error_; }

 protected:
  int fd_ = -1;
  bool stream_ = true;  // false: a datagram socket or raw tty, where 0 bytes is not the end
  std::string error_;
};

class SerialPort final : public FdStream {
 public:
  SerialPort(std::string path, std::uint32_t baud) : path_(std::move(path)), baud_(baud) {}
  [[nodiscard]] core::Status open() override;
  void flush() override;
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::uint32_t baud_;
};

class TcpStream final : public FdStream {
 public:
  TcpStream(std::string host, std::uint16_t port, int connect_timeout_ms = 1000)
      : host_(std::move(host)), port_(port), timeout_ms_(connect_timeout_ms) {}
  [[nodiscard]] core::Status open() override;

 private:
  std::string host_;
  std::uint16_t port_;
  int timeout_ms_;
};

// Listens on a local port and answers whoever sent last (or a configured remote, when given).
class UdpStream final : public FdStream {
 public:
  UdpStream(std::string bind_address, std::uint16_t local_port, std::string remote = {},
            std::uint16_t remote_port = 0)
      : bind_(std::move(bind_address)),
        port_(local_port),
        remote_(std::move(remote)),
        remote_port_(remote_port) {}
  [[nodiscard]] core::Status open() override;
  [[nodiscard]] core::Status read(std::span<std::uint8_t> buf, std::size_t& n) override;
  [[nodiscard]] core::Status write(std::span<const std::uint8_t> bytes) override;
  [[nodiscard]] std::uint16_t local_port() const { return bound_port_; }

 private:
  std::string bind_;
  std::uint16_t port_;
  std::string remote_;
  std::uint16_t remote_port_;
  std::uint16_t bound_port_ = 0;
  std::uint32_t peer_ip_ = 0;  // network byte order, 0: none yet
  std::uint16_t peer_port_ = 0;
};

// termios speed constant for a baud rate; false for one Linux does not have.
[[nodiscard]] bool baud_constant(std::uint32_t baud, unsigned& out);

}  // namespace strider::hal::linux_backend
