#include "strider/hal/scip/scip.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

namespace strider::hal::scip {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

bool is_digit(char c) {
  return c >= '0' && c <= '9';
}

bool parse_uint(std::string_view s, std::uint32_t& out) {
  if (s.empty() || s.size() > 9) return false;
  std::uint32_t v = 0;
  for (const char c : s) {
    if (!is_digit(c)) return false;
    v = v * 10 + static_cast<std::uint32_t>(c - '0');
  }
  out = v;
  return true;
}

void copy_field(std::string_view v, char* out, std::size_t cap) {
  const std::size_t n = std::min(v.size(), cap - 1);
  if (n > 0) std::memcpy(out, v.data(), n);  // an absent field is an empty view (null data)
  out[n] = '\0';
}

}  // namespace

char checksum(std::string_view bytes) {
  unsigned sum = 0;
  for (const char c : bytes) sum += static_cast<unsigned char>(c);
  return static_cast<char>((sum & 0x3F) + 0x30);
}

bool line_sum_ok(std::string_view line, bool parameter_line) {
  if (line.size() < 2) return false;
  const char sent = line.back();
  if (checksum(line.substr(0, line.size() - 1)) == sent) return true;
  return parameter_line && line.size() >= 3 && line[line.size() - 2] == ';' &&
         checksum(line.substr(0, line.size() - 2)) == sent;
}

bool decode(std::string_view chars, std::uint32_t& value) {
  std::uint32_t v = 0;
  for (const char c : chars) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x30 || u > 0x6F) return false;
    v = (v << 6) | (u - 0x30U);
  }
  value = v;
  return true;
}

void encode(std::uint32_t value, std::size_t count, char* out) {
  for (std::size_t i = 0; i < count; ++i) {
    const std::size_t shift = 6 * (count - 1 - i);
    out[i] = static_cast<char>(((value >> shift) & 0x3F) + 0x30);
  }
}

bool LineAssembler::push(char c, std::string_view& line) {
  if (c == '\n' && last_cr_) {  // the LF of a CRLF
    last_cr_ = false;
    return false;
  }
  last_cr_ = c == '\r';
  if (c == '\n' || c == '\r') {
    const bool had_overflow = overflow_;
    overflow_ = false;
    const std::size_t n = n_;
    n_ = 0;
    if (had_overflow) return false;
    line = {buf_, n};
    return true;
  }
  if (overflow_) return false;
  if (n_ == kMaxLine) {
    overflow_ = true;
    ++too_long_;
    return false;
  }
  buf_[n_++] = c;
  return false;
}

const char* to_string(StatusKind k) {
  switch (k) {
    case StatusKind::kOk:
      return "ok";
    case StatusKind::kData:
      return "scan data";
    case StatusKind::kParameter:
      return "parameters refused";
    case StatusKind::kStopped:
      return "processing stopped";
    case StatusKind::kHardware:
      return "hardware fault";
    case StatusKind::kResumed:
      return "resumed after a fault";
    case StatusKind::kTimeAdjust:
      return "in time-adjust mode";
    case StatusKind::kScip11:
      return "SCIP 1.1 sensor";
    case StatusKind::kMalformed:
      return "malformed status";
  }
  return "?";
}

std::string_view Reply::line(std::size_t i) const {
  if (i >= line_count) return {};
  return {chars + starts[i], lengths[i]};
}

StatusKind ReplyParser::classify(const char command[2], const char status[2], std::size_t len,
                                 bool sum_ok) {
  if (len == 1) return StatusKind::kScip11;
  if (len != 3 || !sum_ok) return StatusKind::kMalformed;
  if (status[0] == '0' && status[1] == 'E') return StatusKind::kTimeAdjust;
  if (!is_digit(status[0]) || !is_digit(status[1])) return StatusKind::kMalformed;
  const int code = (status[0] - '0') * 10 + (status[1] - '0');
  const bool bm = command[0] == 'B' && command[1] == 'M';
  const bool tm = command[0] == 'T' && command[1] == 'M';
  if (code == 0) return StatusKind::kOk;
  if (code == 99) return StatusKind::kData;
  if (code == 98) return StatusKind::kResumed;
  if (bm && code == 2) return StatusKind::kOk;                 // the laser was already on
  if (tm && (code == 2 || code == 3)) return StatusKind::kOk;  // already in / out of TM mode
  if (code < 20) return StatusKind::kParameter;
  if (code < 50) return StatusKind::kStopped;
  return StatusKind::kHardware;
}

bool ReplyParser::push(std::string_view line, Reply& reply) {
  if (stage_ == 0) {
    if (line.empty()) return false;  // blank lines between replies (a drained stream)
    echo_len_ = std::min(line.size(), kMaxLine);
    std::memcpy(echo_, line.data(), echo_len_);
    cur_ = Reply{};
    cur_.command[0] = echo_[0];
    cur_.command[1] = echo_len_ > 1 ? echo_[1] : '\0';
    cur_.echo = {echo_, echo_len_};
    parameter_reply_ = (cur_.command[0] == 'P' && cur_.command[1] == 'P') ||
                       (cur_.command[0] == 'V' && cur_.command[1] == 'V') ||
                       (cur_.command[0] == 'I' && cur_.command[1] == 'I');
    used_ = 0;
    stage_ = 1;
    return false;
  }
  if (stage_ == 1) {
    if (line.empty()) {  // an echo with no status: a broken reply
      cur_.kind = StatusKind::kMalformed;
      stage_ = 0;
      reply = cur_;
      reply.chars = chars_;
      reply.starts = starts_;
      reply.lengths = lengths_;
      return true;
    }
    cur_.status_length = line.size();
    cur_.status[0] = line[0];
    cur_.status[1] = line.size() > 1 ? line[1] : '\0';
    cur_.status_sum_ok = line.size() == 3 && checksum(line.substr(0, 2)) == line[2];
    cur_.kind = classify(cur_.command, cur_.status, line.size(), cur_.status_sum_ok);
    stage_ = 2;
    return false;
  }
  if (line.empty()) {
    stage_ = 0;
    reply = cur_;
    reply.chars = chars_;
    reply.starts = starts_;
    reply.lengths = lengths_;
    return true;
  }
  if (!line_sum_ok(line, parameter_reply_)) ++cur_.bad_sums;
  const std::size_t body = line.size() >= 1 ? line.size() - 1 : 0;  // the sum removed
  if (cur_.line_count == kMaxReplyLines || used_ + body > kMaxReplyChars || body > 255) {
    ++cur_.overflow_lines;
    ++overflows_;
    return false;
  }
  std::memcpy(chars_ + used_, line.data(), body);
  starts_[cur_.line_count] = static_cast<std::uint16_t>(used_);
  lengths_[cur_.line_count] = static_cast<std::uint8_t>(body);
  ++cur_.line_count;
  used_ += body;
  return false;
}

// ---------------------------------------------------------------------------- parameters

std::string_view find_value(const Reply& r, std::string_view key) {
  for (std::size_t i = 0; i < r.line_count; ++i) {
    std::string_view l = r.line(i);
    if (l.size() > key.size() && l.substr(0, key.size()) == key && l[key.size()] == ':') {
      l.remove_prefix(key.size() + 1);
      const std::size_t semi = l.rfind(';');
      return semi == std::string_view::npos ? l : l.substr(0, semi);
    }
  }
  return {};
}

core::Status parse_parameters(const Reply& r, SensorModel& out) {
  if (r.kind != StatusKind::kOk) return {core::StatusCode::kIoError, "PP: status not 00"};
  if (r.bad_sums > 0) return {core::StatusCode::kIoError, "PP: a line checksum failed"};
  SensorModel m;
  copy_field(find_value(r, "MODL"), m.model, sizeof m.model);
  struct Field {
    const char* key;
    std::uint32_t* value;
    const char* missing;
  };
  const Field fields[] = {
      {"DMIN", &m.dmin, "PP: DMIN missing or not a number"},
      {"DMAX", &m.dmax, "PP: DMAX missing or not a number"},
      {"ARES", &m.ares, "PP: ARES missing or not a number"},
      {"AMIN", &m.amin, "PP: AMIN missing or not a number"},
      {"AMAX", &m.amax, "PP: AMAX missing or not a number"},
      {"AFRT", &m.afrt, "PP: AFRT missing or not a number"},
      {"SCAN", &m.scan_rpm, "PP: SCAN missing or not a number"},
  };
  for (const Field& f : fields) {
    if (!parse_uint(find_value(r, f.key), *f.value)) {
      return {core::StatusCode::kInvalidArgument, f.missing};
    }
  }
  if (m.ares == 0) return {core::StatusCode::kInvalidArgument, "PP: ARES is 0 (steps per turn)"};
  if (m.scan_rpm == 0) return {core::StatusCode::kInvalidArgument, "PP: SCAN is 0 (rpm)"};
  if (m.amax == 0 || m.amax <= m.amin || m.amax >= m.ares) {
    return {core::StatusCode::kInvalidArgument, "PP: AMAX must exceed AMIN and stay below ARES"};
  }
  if (m.afrt < m.amin || m.afrt > m.amax) {
    return {core::StatusCode::kInvalidArgument, "PP: AFRT outside AMIN..AMAX"};
  }
  if (m.dmax == 0 || m.dmax <= m.dmin) {
    return {core::StatusCode::kInvalidArgument, "PP: DMAX must exceed DMIN"};
  }
  out = m;
  return core::Status::ok();
}

core::Status parse_version(const Reply& r, VersionInfo& out) {
  if (r.kind != StatusKind::kOk) return {core::StatusCode::kIoError, "VV: status not 00"};
  if (r.bad_sums > 0) return {core::StatusCode::kIoError, "VV: a line checksum failed"};
  VersionInfo v;
  copy_field(find_value(r, "VEND"), v.vendor, sizeof v.vendor);
  copy_field(find_value(r, "PROD"), v.product, sizeof v.product);
  copy_field(find_value(r, "FIRM"), v.firmware, sizeof v.firmware);
  copy_field(find_value(r, "PROT"), v.protocol, sizeof v.protocol);
  copy_field(find_value(r, "SERI"), v.serial, sizeof v.serial);
  if (v.protocol[0] == '\0') return {core::StatusCode::kInvalidArgument, "VV: PROT missing"};
  out = v;
  return core::Status::ok();
}

// ---------------------------------------------------------------------------- scans

const char* to_string(ScanError e) {
  switch (e) {
    case ScanError::kNone:
      return "ok";
    case ScanError::kStatus:
      return "not a scan reply";
    case ScanError::kChecksum:
      return "line checksum failed";
    case ScanError::kTimestamp:
      return "bad timestamp line";
    case ScanError::kCharacter:
      return "character outside 0x30..0x6F";
    case ScanError::kMultiEcho:
      return "multi-echo data";
    case ScanError::kLength:
      return "wrong number of steps";
  }
  return "?";
}

ScanError decode_scan(const Reply& r, const ScanRequest& req, const SensorModel& model,
                      std::uint32_t& timestamp_ms, std::span<float> ranges,
                      std::span<float> intensities) {
  if (r.kind != StatusKind::kOk && r.kind != StatusKind::kData) return ScanError::kStatus;
  if (r.bad_sums > 0 || r.overflow_lines > 0) return ScanError::kChecksum;
  if (r.line_count < 1) return ScanError::kTimestamp;
  const std::string_view ts = r.line(0);
  if (ts.size() != 4) return ScanError::kTimestamp;
  if (!decode(ts, timestamp_ms)) return ScanError::kCharacter;
  const std::uint32_t steps = req.count();
  const std::uint32_t per_step = req.intensity ? 6 : req.chars;
  if (ranges.size() < steps || (req.intensity && intensities.size() < steps)) {
    return ScanError::kLength;
  }
  // Values wrap across lines: carry a partial group from one line to the next.
  char group[6];
  std::size_t have = 0;
  std::uint32_t step = 0;
  for (std::size_t i = 1; i < r.line_count; ++i) {
    for (const char c : r.line(i)) {
      if (c == '&') return ScanError::kMultiEcho;
      if (step == steps) return ScanError::kLength;  // more steps than requested
      group[have++] = c;
      if (have < per_step) continue;
      have = 0;
      std::uint32_t mm = 0;
      if (!decode({group, req.chars}, mm)) return ScanError::kCharacter;
      // Below DMIN the value is an error code; DMAX and beyond is no return.
      ranges[step] = (mm < model.dmin || mm >= model.dmax) ? kNaN : static_cast<float>(mm) * 1e-3F;
      if (req.intensity) {
        std::uint32_t in = 0;
        if (!decode({group + 3, 3}, in)) return ScanError::kCharacter;
        intensities[step] = static_cast<float>(in);
      }
      ++step;
    }
  }
  if (have != 0 || step != steps) return ScanError::kLength;
  return ScanError::kNone;
}

std::size_t format_scan_command(const ScanRequest& req, bool continuous, std::uint32_t interval,
                                std::uint32_t scans, char* out, std::size_t cap) {
  const char a = continuous ? 'M' : 'G';
  const char b = req.intensity ? 'E' : (req.chars == 2 ? 'S' : 'D');
  int n = 0;
  if (continuous) {
    n = std::snprintf(out, cap, "%c%c%04u%04u%02u%01u%02u\n", a, b, req.start, req.end, req.cluster,
                      interval, scans);
  } else {
    n = std::snprintf(out, cap, "%c%c%04u%04u%02u\n", a, b, req.start, req.end, req.cluster);
  }
  return n > 0 && static_cast<std::size_t>(n) < cap ? static_cast<std::size_t>(n) : 0;
}

}  // namespace strider::hal::scip
