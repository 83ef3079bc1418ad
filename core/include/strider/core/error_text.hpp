#pragma once
// A fixed-size error message for start-up paths that explain why they failed ("init: ...: ..."),
// filled printf-style; no allocation, so it is usable from anywhere.
namespace strider::core {

struct ErrorText {
  char text[256] = {0};
  void set(const char* fmt, ...)
#if defined(__GNUC__)
      __attribute__((format(printf, 2, 3)))
#endif
      ;
};

}  // namespace strider::core
