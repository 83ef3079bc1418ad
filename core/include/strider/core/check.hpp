#pragma once
// Bounds checks for the fixed containers. Compiled in for debug and asan builds
// (STRIDER_BOUNDS_CHECKS); a failed check prints where and aborts, so tests can catch it.

namespace strider::core {
[[noreturn]] void check_failed(const char* expr, const char* file, int line);
}  // namespace strider::core

#if defined(STRIDER_BOUNDS_CHECKS)
#define STRIDER_BOUNDS_CHECK(cond) \
  ((cond) ? static_cast<void>(0) : ::strider::core::check_failed(#cond, __FILE__, __LINE__))
inline constexpr bool kStriderBoundsChecks = true;
#else
#define STRIDER_BOUNDS_CHECK(cond) static_cast<void>(0)
inline constexpr bool kStriderBoundsChecks = false;
#endif
