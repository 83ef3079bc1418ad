#pragma once
// Hokuyo SCIP 2.0, to the byte: line framing (LF, CR or CRLF), line checksums (the parameter-line
// variant that leaves out the ';' too), 2 / 3 / 4-character 6-bit decoding, replies (echo, status,
// data lines, empty line) assembled without allocation, status codes mapped to error kinds,
// parameter replies (VV, PP, II) and scan replies (GD / MD, with or without ME intensity).
//
// Nothing here touches a device: the scanner driver (scip_scanner.hpp) feeds it bytes.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "strider/core/status.hpp"

namespace strider::hal::scip {

inline constexpr std::size_t kMaxLine = 128;        // longest line accepted (data lines are 65)
inline constexpr std::size_t kMaxReplyLines = 192;  // ME over 1081 steps is ~103 data lines
inline constexpr std::size_t kMaxReplyChars = 8192;
inline constexpr std::uint32_t kTimestampWrap = 1U << 24;  // ms: 4 characters of 6 bits

// (sum of the bytes & 0x3F) + 0x30.
[[nodiscard]] char checksum(std::string_view bytes);
// A line with its sum as the last character; `parameter_line` also accepts the sum over all but
// the ';' before it (PP / VV / II lines).
[[nodiscard]] bool line_sum_ok(std::string_view line, bool parameter_line);
// 6-bit groups of `chars` characters (each + 0x30); false on a character outside 0x30..0x6F.
[[nodiscard]] bool decode(std::string_view chars, std::uint32_t& value);
// Writes `count` characters of `value` into `out`.
void encode(std::uint32_t value, std::size_t count, char* out);

// Splits a byte stream into lines; a CR followed by LF ends one line. Too long a line is
// discarded whole (and counted) up to its end.
class LineAssembler {
 public:
  // Feeds one byte; true when `line` holds a completed line (without its terminator).
  [[nodiscard]] bool push(char c, std::string_view& line);
  void reset() {
    n_ = 0;
    overflow_ = false;
    last_cr_ = false;
  }
  [[nodiscard]] std::uint64_t too_long() const { return too_long_; }

 private:
  char buf_[kMaxLine] = {};
  std::size_t n_ = 0;
  bool overflow_ = false;
  bool last_cr_ = false;
  std::uint64_t too_long_ = 0;
};

enum class StatusKind : std::uint8_t {
  kOk,          // 00, and 02 for BM (laser already on) / 03 ... per command
  kData,        // 99: a scan of a continuous stream follows
  kParameter,   // 01..19: the command's parameters were refused
  kStopped,     // 21..49: processing stopped
  kHardware,    // 50..97: a hardware fault
  kResumed,     // 98: resumed after a fault
  kTimeAdjust,  // 0E: refused; on QT it means the sensor is in time-adjust mode
  kScip11,      // a SCIP 1.1 sensor (single-character status)
  kMalformed,   // non-numeric, wrong sum, missing
};
[[nodiscard]] const char* to_string(StatusKind k);

struct Reply {
  char command[2] = {0, 0};
  std::string_view echo;  // whole echo line (with parameters and tag)
  char status[2] = {0, 0};
  bool status_sum_ok = false;
  std::size_t status_length = 0;
  StatusKind kind = StatusKind::kMalformed;
  std::size_t line_count = 0;  // data lines
  std::size_t bad_sums = 0;    // data lines whose sum failed
  std::size_t overflow_lines = 0;
  // Data line i, sum removed.
  [[nodiscard]] std::string_view line(std::size_t i) const;
  const char* chars = nullptr;
  const std::uint16_t* starts = nullptr;
  const std::uint8_t* lengths = nullptr;
};

// Assembles replies from lines. An empty line ends a reply; so does reaching its limits.
class ReplyParser {
 public:
  // Feeds one line; true when `reply` is a complete reply (valid until the next push).
  [[nodiscard]] bool push(std::string_view line, Reply& reply);
  void reset() { stage_ = 0; }
  [[nodiscard]] std::uint64_t overflows() const { return overflows_; }

 private:
  // Wire classification with the command in hand.
  static StatusKind classify(const char command[2], const char status[2], std::size_t len,
                             bool sum_ok);
  int stage_ = 0;  // 0: want echo, 1: want status, 2: data lines
  char echo_[kMaxLine] = {};
  std::size_t echo_len_ = 0;
  Reply cur_{};
  bool parameter_reply_ = false;
  char chars_[kMaxReplyChars] = {};
  std::size_t used_ = 0;
  std::uint16_t starts_[kMaxReplyLines] = {};
  std::uint8_t lengths_[kMaxReplyLines] = {};
  std::uint64_t overflows_ = 0;
};

// ---------------------------------------------------------------------------- parameters

struct SensorModel {
  char model[64] = {};
  std::uint32_t dmin = 0, dmax = 0;  // mm
  std::uint32_t ares = 0;            // steps per revolution
  std::uint32_t amin = 0, amax = 0;  // first and last measurable step
  std::uint32_t afrt = 0;            // step facing forward
  std::uint32_t scan_rpm = 0;
};

struct VersionInfo {
  char vendor[48] = {}, product[64] = {}, firmware[48] = {}, protocol[32] = {}, serial[32] = {};
};

// The value of KEY in a PP / VV / II reply ("KEY:value;"), or an empty view.
[[nodiscard]] std::string_view find_value(const Reply& r, std::string_view key);
// PP: every field present and usable (ARES, SCAN > 0, AMIN <= AFRT <= AMAX < ARES, DMIN < DMAX).
// The error names the field.
[[nodiscard]] core::Status parse_parameters(const Reply& r, SensorModel& out);
[[nodiscard]] core::Status parse_version(const Reply& r, VersionInfo& out);

// ---------------------------------------------------------------------------- scans

struct ScanRequest {
  std::uint32_t start = 0, end = 0;  // steps
  std::uint32_t cluster = 1;
  std::uint32_t chars = 3;  // 3 (MD / GD), 2 (MS / GS)
  bool intensity = false;   // ME / GE: range and intensity, 3 characters each
  [[nodiscard]] std::uint32_t count() const {
    return cluster == 0 || end < start ? 0 : (end - start) / cluster + 1;
  }
};

enum class ScanError : std::uint8_t {
  kNone = 0,
  kStatus,     // not a scan reply
  kChecksum,   // a data line's sum failed
  kTimestamp,  // missing or bad timestamp line
  kCharacter,  // a character outside 0x30..0x6F
  kMultiEcho,  // '&': multi-echo data never requested
  kLength,     // too many or too few characters for the steps
};
[[nodiscard]] const char* to_string(ScanError e);

// Decodes a GD / MD / GE / ME reply into ranges (m; NaN below DMIN or at / above DMAX: those
// values are error codes) and, with intensity, intensities. `ranges` needs req.count() entries.
[[nodiscard]] ScanError decode_scan(const Reply& r, const ScanRequest& req,
                                    const SensorModel& model, std::uint32_t& timestamp_ms,
                                    std::span<float> ranges, std::span<float> intensities);

// Command text (with LF) into `out`; returns the length.
std::size_t format_scan_command(const ScanRequest& req, bool continuous, std::uint32_t interval,
                                std::uint32_t scans, char* out, std::size_t cap);

}  // namespace strider::hal::scip
