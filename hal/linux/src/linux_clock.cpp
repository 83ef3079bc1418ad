#include "strider/hal/linux/linux_clock.hpp"

#include <cerrno>
#include <ctime>

namespace strider::hal::linux_backend {

TimeNs LinuxClock::now() const {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<TimeNs>(ts.tv_sec) * core::kNsPerS + ts.tv_nsec;
}

void LinuxClock::sleep_until(TimeNs deadline) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline / core::kNsPerS);
  ts.tv_nsec = static_cast<long>(deadline % core::kNsPerS);
  while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace strider::hal::linux_backend
