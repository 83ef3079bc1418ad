#pragma once
// Time is 64-bit signed nanoseconds everywhere: no wrap in any realistic uptime (292 years).
#include <cstdint>

namespace strider::core {

using TimeNs = std::int64_t;

inline constexpr TimeNs kNsPerUs = 1'000;
inline constexpr TimeNs kNsPerMs = 1'000'000;
inline constexpr TimeNs kNsPerS = 1'000'000'000;

constexpr TimeNs from_us(std::int64_t us) {
  return us * kNsPerUs;
}
constexpr TimeNs from_ms(std::int64_t ms) {
  return ms * kNsPerMs;
}
constexpr TimeNs from_seconds(double s) {
  return static_cast<TimeNs>(s * 1e9);
}
constexpr double to_seconds(TimeNs t) {
  return static_cast<double>(t) * 1e-9;
}
constexpr double to_us(TimeNs t) {
  return static_cast<double>(t) * 1e-3;
}

}  // namespace strider::core
