#include "strider/hal/linux/pty.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>

#include "strider/core/log.hpp"
#include "strider/hal/linux/byte_streams.hpp"

namespace strider::hal::linux_backend {

bool PtyPair::open(std::string& error) {
  master = hal::linux_backend::open_pty_master();
  if (master < 0) {
    error = "no pseudo terminal (/dev/ptmx): " + core::errno_string(errno);
    return false;
  }
  if (::grantpt(master) != 0 || ::unlockpt(master) != 0) {
    error = "pseudo terminal not unlocked: " + core::errno_string(errno);
    return false;
  }
  char name[128];
  if (::ptsname_r(master, name, sizeof name) != 0) {
    error = "ptsname: " + core::errno_string(errno);
    return false;
  }
  slave = name;
  watch = ::open(name, O_RDONLY | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (watch < 0) {
    error = "" + slave + ": " + core::errno_string(errno);
    return false;
  }
  // Raw from the start: an echoing line discipline would hand the device's bytes back to it.
  termios t{};
  if (::tcgetattr(watch, &t) != 0) {
    error = "" + slave + ": not a terminal";
    return false;
  }
  ::cfmakeraw(&t);
  (void)::tcsetattr(watch, TCSANOW, &t);
  return true;
}

void PtyPair::close() {
  if (master >= 0) ::close(master);
  if (watch >= 0) ::close(watch);
  master = watch = -1;
}

bool PtyPair::write(const std::uint8_t* data, std::size_t n) {
  std::size_t done = 0;
  while (done < n) {
    const ssize_t w = ::write(master, data + done, n - done);
    if (w <= 0) {
      if (w < 0 && errno == EINTR) continue;
      return false;  // the slave's buffer is full: the rest is lost, as a UART would lose it
    }
    done += static_cast<std::size_t>(w);
  }
  pollfd p{watch, POLLIN, 0};
  (void)::poll(&p, 1, 20);
  return true;
}

std::size_t PtyPair::read(std::uint8_t* data, std::size_t cap) {
  const ssize_t r = ::read(master, data, cap);
  return r > 0 ? static_cast<std::size_t>(r) : 0;
}

}  // namespace strider::hal::linux_backend
