#include "strider/core/check.hpp"

#include <cstdio>
#include <cstdlib>

#include "strider/core/status.hpp"

namespace strider::core {

void check_failed(const char* expr, const char* file, int line) {
  std::fprintf(stderr, "strider: bounds check failed: %s at %s:%d\n", expr, file, line);
  std::abort();
}

const char* to_string(StatusCode code) {
  switch (code) {
    case StatusCode::kOk:
      return "ok";
    case StatusCode::kNoData:
      return "no data";
    case StatusCode::kInvalidArgument:
      return "invalid argument";
    case StatusCode::kOutOfRange:
      return "out of range";
    case StatusCode::kCapacityExceeded:
      return "capacity exceeded";
    case StatusCode::kTimeout:
      return "timeout";
    case StatusCode::kIoError:
      return "I/O error";
    case StatusCode::kNotConnected:
      return "not connected";
    case StatusCode::kUnavailable:
      return "unavailable";
    case StatusCode::kInternal:
      return "internal error";
  }
  return "unknown";
}

}  // namespace strider::core
