#pragma once
// Logging without allocation: formats into a stack buffer and writes one line to stderr.
// Stateless on purpose (no logger singleton); callers that need throttling keep a counter.
#include <cstdarg>
#include <string>

namespace strider::core {

enum class LogLevel { kDebug, kInfo, kWarn, kError };

#if defined(__GNUC__)
__attribute__((format(printf, 2, 3)))
#endif
void log(LogLevel level, const char* fmt, ...);

#if defined(__GNUC__)
__attribute__((format(printf, 2, 0)))
#endif
void vlog(LogLevel level, const char* fmt, va_list args);

// Thread-safe strerror: the text of errno value `err`, written into `buf` if needed.
const char* errno_text(int err, char* buf, unsigned long size);

// The same as a string, for start-up and reconnect messages (not the hot path).
inline std::string errno_string(int err) {
  char buf[128];
  return errno_text(err, buf, sizeof buf);
}

}  // namespace strider::core
