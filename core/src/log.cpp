#include "strider/core/log.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstring>

namespace strider::core {

namespace {
const char* prefix(LogLevel level) {
  switch (level) {
    case LogLevel::kDebug:
      return "strider [debug] ";
    case LogLevel::kInfo:
      return "strider: ";
    case LogLevel::kWarn:
      return "strider: warning: ";
    case LogLevel::kError:
      return "strider: error: ";
  }
  return "strider: ";
}
}  // namespace

void vlog(LogLevel level, const char* fmt, va_list args) {
  char line[512];
  int n = std::snprintf(line, sizeof line, "%s", prefix(level));
  if (n < 0) return;
  int m = std::vsnprintf(line + n, sizeof line - static_cast<unsigned>(n), fmt, args);
  if (m < 0) return;
  std::size_t len = static_cast<std::size_t>(n) + static_cast<std::size_t>(m);
  if (len > sizeof line - 2) len = sizeof line - 2;
  line[len++] = '\n';
  // One write() per line so lines from rate-group threads do not interleave.
  ssize_t w = ::write(STDERR_FILENO, line, len);
  (void)w;
}

const char* errno_text(int err, char* buf, unsigned long size) {
  // GNU strerror_r: returns a pointer to the text (static, or written into buf).
  return ::strerror_r(err, buf, size);
}

void log(LogLevel level, const char* fmt, ...) {
  va_list args;
  va_start(args, fmt);
  vlog(level, fmt, args);
  va_end(args);
}

}  // namespace strider::core
