#include "strider/core/error_text.hpp"

#include <cstdarg>
#include <cstdio>

namespace strider::core {

void ErrorText::set(const char* fmt, ...) {
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(text, sizeof text, fmt, args);
  va_end(args);
}

}  // namespace strider::core
