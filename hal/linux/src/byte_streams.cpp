#include "strider/hal/linux/byte_streams.hpp"
#include "strider/core/log.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace strider::hal::linux_backend {
namespace {

// Thread-safe error text.
bool resolve(const std::string& host, std::uint16_t port, sockaddr_in& out) {
  std::memset(&out, 0, sizeof out);
  out.sin_family = AF_INET;
  out.sin_port = htons(port);
  if (host.empty()) {
    out.sin_addr.s_addr = htonl(INADDR_ANY);
    return true;
  }
  if (inet_pton(AF_INET, host.c_str(), &out.sin_addr) == 1) return true;
  addrinfo hints{};
  hints.ai_family = AF_INET;
  addrinfo* res = nullptr;
  if (getaddrinfo(host.c_str(), nullptr, &hints, &res) != 0 || res == nullptr) return false;
  out.sin_addr = reinterpret_cast<sockaddr_in*>(res->ai_addr)->sin_addr;
  freeaddrinfo(res);
  return true;
}

}  // namespace

bool baud_constant(std::uint32_t baud, unsigned& out) {
  struct Entry {
    std::uint32_t baud;
    speed_t constant;
  };
  static constexpr Entry kRates[] = {
      {9600, B9600},       {19200, B19200},     {38400, B38400},     {57600, B57600},
      {115200, B115200},   {230400, B230400},   {460800, B460800},   {500000, B500000},
      {576000, B576000},   {921600, B921600},   {1000000, B1000000}, {1500000, B1500000},
      {2000000, B2000000}, {3000000, B3000000},
  };
  for (const Entry& e : kRates) {
    if (e.baud == baud) {
      out = e.constant;
      return true;
    }
  }
  return false;
}

int open_pty_master() {
  const int fd = ::posix_openpt(O_RDWR | O_NOCTTY);
  if (fd >= 0) {
    (void)::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK);
    (void)::fcntl(fd, F_SETFD, FD_CLOEXEC);
  }
  return fd;
}

FdStream::~FdStream() {
  FdStream::close();
}

void FdStream::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

core::Status FdStream::read(std::span<std::uint8_t> buf, std::size_t& n) {
  n = 0;
  if (fd_ < 0) return {core::StatusCode::kNotConnected, "link not open"};
  for (;;) {
    const ssize_t r = ::read(fd_, buf.data(), buf.size());
    if (r > 0) {
      n = static_cast<std::size_t>(r);
      return core::Status::ok();
    }
    if (r == 0) {
      if (!stream_) {
        // A hung-up tty (the USB device unplugged, the pty's other end closed) also reads 0:
        // only poll tells it from "nothing yet".
        pollfd p{fd_, POLLIN, 0};
        if (::poll(&p, 1, 0) == 1 && (p.revents & (POLLHUP | POLLERR | POLLNVAL)) != 0) {
          error_ = "device hung up";
          return {core::StatusCode::kNotConnected, "device hung up"};
        }
        return core::Status::ok();
      }
      error_ = "peer closed the link";
      return {core::StatusCode::kNotConnected, "peer closed the link"};
    }
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK) return core::Status::ok();
    error_ = core::errno_string(errno);  // ENODEV / EIO: unplugged; the driver reopens
    return {core::StatusCode::kIoError, "link read failed"};
  }
}

core::Status FdStream::write(std::span<const std::uint8_t> bytes) {
  if (fd_ < 0) return {core::StatusCode::kNotConnected, "link not open"};
  std::size_t done = 0;
  int spins = 0;
  while (done < bytes.size()) {
    const ssize_t w = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (w > 0) {
      done += static_cast<std::size_t>(w);
      continue;
    }
    if (w < 0 && errno == EINTR) continue;
    if (w < 0 && (errno == EAGAIN || errno == EWOULDBLOCK) && ++spins < 3) {
      pollfd p{fd_, POLLOUT, 0};
      (void)::poll(&p, 1, 5);  // commands are a few bytes: a full link is an error, not a wait
      continue;
    }
    error_ = w < 0 ? core::errno_string(errno) : "short write";
    return {core::StatusCode::kIoError, "link write failed"};
  }
  return core::Status::ok();
}

core::Status SerialPort::open() {
  close();
  unsigned speed = 0;
  if (!baud_constant(baud_, speed)) {
    error_ = "unsupported baud rate " + std::to_string(baud_);
    return {core::StatusCode::kInvalidArgument, "unsupported baud rate"};
  }
  fd_ = ::open(path_.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) {
    error_ = path_ + ": " + core::errno_string(errno);
    return {core::StatusCode::kNotConnected, "serial port cannot be opened"};
  }
  // A raw tty with VMIN = VTIME = 0 reads 0 bytes when nothing is there; a vanished device
  // reads EIO (hang-up), so 0 is never the end here.
  stream_ = false;
  termios t{};
  if (tcgetattr(fd_, &t) != 0) {
    error_ = path_ + ": not a terminal: " + core::errno_string(errno);
    close();
    return {core::StatusCode::kInvalidArgument, "not a serial port"};
  }
  cfmakeraw(&t);
  t.c_cflag |= CLOCAL | CREAD;
  t.c_cflag &= ~static_cast<tcflag_t>(CRTSCTS | CSTOPB);
  t.c_cc[VMIN] = 0;
  t.c_cc[VTIME] = 0;
  cfsetispeed(&t, speed);
  cfsetospeed(&t, speed);
  if (tcsetattr(fd_, TCSANOW, &t) != 0) {
    error_ = path_ + ": " + core::errno_string(errno);
    close();
    return {core::StatusCode::kIoError, "serial port cannot be configured"};
  }
  tcflush(fd_, TCIOFLUSH);
  return core::Status::ok();
}

void SerialPort::flush() {
  if (fd_ >= 0) tcflush(fd_, TCIOFLUSH);
}

core::Status TcpStream::open() {
  close();
  sockaddr_in addr{};
  if (!resolve(host_, port_, addr)) {
    error_ = host_ + ": cannot be resolved";
    return {core::StatusCode::kInvalidArgument, "host cannot be resolved"};
  }
  fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) {
    error_ = core::errno_string(errno);
    return {core::StatusCode::kIoError, "socket failed"};
  }
  const int one = 1;
  (void)setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  if (::connect(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    if (errno != EINPROGRESS) {
      error_ = core::errno_string(errno);
      close();
      return {core::StatusCode::kNotConnected, "connect failed"};
    }
    pollfd p{fd_, POLLOUT, 0};
    int err = 0;
    socklen_t len = sizeof err;
    if (::poll(&p, 1, timeout_ms_) != 1 || getsockopt(fd_, SOL_SOCKET, SO_ERROR, &err, &len) != 0 ||
        err != 0) {
      error_ = err != 0 ? core::errno_string(err) : "connect timed out";
      close();
      return {core::StatusCode::kNotConnected, "connect failed"};
    }
  }
  return core::Status::ok();
}

core::Status UdpStream::open() {
  close();
  stream_ = false;
  sockaddr_in addr{};
  if (!resolve(bind_, port_, addr)) {
    error_ = bind_ + ": cannot be resolved";
    return {core::StatusCode::kInvalidArgument, "bind address cannot be resolved"};
  }
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0 || ::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    error_ = core::errno_string(errno);
    close();
    return {core::StatusCode::kNotConnected, "udp bind failed"};
  }
  socklen_t len = sizeof addr;
  (void)getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len);
  bound_port_ = ntohs(addr.sin_port);
  if (!remote_.empty()) {
    sockaddr_in r{};
    if (!resolve(remote_, remote_port_, r)) {
      error_ = remote_ + ": cannot be resolved";
      close();
      return {core::StatusCode::kInvalidArgument, "remote cannot be resolved"};
    }
    peer_ip_ = r.sin_addr.s_addr;
    peer_port_ = r.sin_port;
  }
  return core::Status::ok();
}

core::Status UdpStream::read(std::span<std::uint8_t> buf, std::size_t& n) {
  n = 0;
  if (fd_ < 0) return {core::StatusCode::kNotConnected, "link not open"};
  sockaddr_in from{};
  socklen_t len = sizeof from;
  const ssize_t r =
      ::recvfrom(fd_, buf.data(), buf.size(), 0, reinterpret_cast<sockaddr*>(&from), &len);
  if (r < 0) {
    if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return core::Status::ok();
    error_ = core::errno_string(errno);
    return {core::StatusCode::kIoError, "udp receive failed"};
  }
  if (remote_.empty()) {  // answer whoever talks to us
    peer_ip_ = from.sin_addr.s_addr;
    peer_port_ = from.sin_port;
  }
  n = static_cast<std::size_t>(r);
  return core::Status::ok();
}

core::Status UdpStream::write(std::span<const std::uint8_t> bytes) {
  if (fd_ < 0) return {core::StatusCode::kNotConnected, "link not open"};
  if (peer_port_ == 0) return core::Status::ok();  // nobody to talk to yet: nothing is lost
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_addr.s_addr = peer_ip_;
  to.sin_port = peer_port_;
  const ssize_t w = ::sendto(fd_, bytes.data(), bytes.size(), MSG_DONTWAIT,
                             reinterpret_cast<sockaddr*>(&to), sizeof to);
  if (w != static_cast<ssize_t>(bytes.size())) {
    error_ = w < 0 ? core::errno_string(errno) : "short datagram";
    return {core::StatusCode::kIoError, "udp send failed"};
  }
  return core::Status::ok();
}

}  // namespace strider::hal::linux_backend
