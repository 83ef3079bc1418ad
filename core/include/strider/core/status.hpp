#pragma once
// Status results for the hot path: no exceptions, no allocation. Messages are static strings.
#include <cstdint>

namespace strider::core {

enum class StatusCode : std::uint8_t {
  kOk = 0,
  kNoData,  // nothing new to read; not an error
  kInvalidArgument,
  kOutOfRange,
  kCapacityExceeded,  // a fixed buffer or pool is full
  kTimeout,
  kIoError,
  kNotConnected,
  kUnavailable,
  kInternal,
};

const char* to_string(StatusCode code);

class [[nodiscard]] Status {
 public:
  constexpr Status() = default;
  constexpr Status(StatusCode code, const char* message) : code_(code), message_(message) {}

  static constexpr Status ok() { return {}; }
  static constexpr Status no_data() { return {StatusCode::kNoData, "no data"}; }

  [[nodiscard]] constexpr bool is_ok() const { return code_ == StatusCode::kOk; }
  [[nodiscard]] constexpr StatusCode code() const { return code_; }
  [[nodiscard]] constexpr const char* message() const { return message_; }

 private:
  StatusCode code_ = StatusCode::kOk;
  const char* message_ = "ok";
};

}  // namespace strider::core
