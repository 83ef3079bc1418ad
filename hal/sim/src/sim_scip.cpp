#include "strider/hal/sim/sim_scip.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace strider::hal::sim {
namespace {

bool digits(const char* s, std::size_t n, std::uint32_t& v) {
  v = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (s[i] < '0' || s[i] > '9') return false;
    v = v * 10 + static_cast<std::uint32_t>(s[i] - '0');
  }
  return true;
}

}  // namespace

SimScipDevice::SimScipDevice(const SimScipConfig& cfg, const Clock& clock, ScanSource* source)
    : cfg_(cfg), clock_(clock), source_(source), rng_(cfg.seed) {
  if (cfg_.model.ares == 0 && cfg_.model.scan_rpm == 0) {  // the UTM-30LX
    scip::SensorModel& m = cfg_.model;
    std::snprintf(m.model, sizeof m.model, "UTM-30LX(Hokuyo Automatic Co.,Ltd.)");
    m.dmin = 23;
    m.dmax = 60000;
    m.ares = 1440;
    m.amin = 0;
    m.amax = 1080;
    m.afrt = 540;
    m.scan_rpm = 2400;
  }
  boot_ = clock.now();
  scip2_ = !cfg.start_scip11;
  time_adjust_ = cfg.start_time_adjust;
  if (cfg.start_streaming) {
    laser_ = streaming_ = true;
    req_ = {cfg_.model.amin, cfg_.model.amax, 1, 3, false};
    std::snprintf(echo_, sizeof echo_, "MD%04u%04u0100", req_.start, req_.end);
    echo_n_ = std::strlen(echo_);
    next_scan_ = 0;
  }
}

std::uint32_t SimScipDevice::sensor_ms() const {
  const auto ms = static_cast<std::uint64_t>((clock_.now() - boot_) / core::kNsPerMs);
  return static_cast<std::uint32_t>((ms + cfg_.time_base_ms) % scip::kTimestampWrap);
}

void SimScipDevice::reboot() {
  boot_ = clock_.now();
  cfg_.time_base_ms = 0;
  laser_ = streaming_ = time_adjust_ = false;
  scip2_ = !cfg_.start_scip11;
  in_n_ = 0;
  out_size_ = 0;
}

void SimScipDevice::inject_garbage(std::size_t bytes) {
  for (std::size_t i = 0; i < bytes; ++i) {
    const auto c = static_cast<char>(rng_.next() & 0xFF);
    put(&c, 1);
  }
}

void SimScipDevice::put(const char* s, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    if (out_size_ == kOut) {
      out_head_ = (out_head_ + 1) % kOut;  // overrun: the oldest byte is lost
      --out_size_;
      ++overruns_;
    }
    out_[(out_head_ + out_size_) % kOut] = static_cast<std::uint8_t>(s[i]);
    ++out_size_;
  }
}

void SimScipDevice::put_line(const char* s, std::size_t n) {
  put(s, n);
  put("\n", 1);
}

void SimScipDevice::put_sum_line(const char* s, std::size_t n) {
  char line[80];
  std::memcpy(line, s, n);
  line[n] = scip::checksum({s, n});
  put_line(line, n + 1);
}

void SimScipDevice::put_status(const char* code) {
  put_sum_line(code, 2);
}

void SimScipDevice::receive(std::span<const std::uint8_t> bytes) {
  if (silent_) return;
  for (const std::uint8_t b : bytes) {
    const char c = static_cast<char>(b);
    if (c == '\n' || c == '\r') {
      if (in_n_ > 0) command(in_, in_n_);
      in_n_ = 0;
      continue;
    }
    if (in_n_ < sizeof in_) in_[in_n_++] = c;
  }
}

void SimScipDevice::command(const char* line, std::size_t n) {
  ++commands_;
  put_line(line, n);  // the echo
  if (!scip2_) {
    // SCIP 1.1 knows one-letter commands; the switch to 2.0 is the only one modelled.
    if (n == 7 && std::memcmp(line, "SCIP2.0", 7) == 0) {
      scip2_ = true;
      put_line("0", 1);
    } else {
      put_line("E", 1);
    }
    put("\n", 1);
    return;
  }
  const std::string_view cmd(line, std::min<std::size_t>(n, 2));
  if (time_adjust_ && cmd != "TM") {
    put_status("0E");  // refused: in time-adjust mode
    put("\n", 1);
    return;
  }
  char ps[96];
  if (cmd == "VV") {
    put_status("00");
    const char* lines[] = {"VEND:Hokuyo Automatic Co.,Ltd.", "PROD:SOKUIKI Sensor TOP-URG UTM-30LX",
                           "FIRM:1.1.1(2026-12-01)", "PROT:SCIP 2.0", "SERI:00000001"};
    for (const char* l : lines) {
      const int k = std::snprintf(ps, sizeof ps, "%s;", l);
      put_sum_line(ps, static_cast<std::size_t>(k));
    }
  } else if (cmd == "PP") {
    put_status("00");
    const scip::SensorModel& m = cfg_.model;
    const std::uint32_t vals[] = {m.dmin, m.dmax, m.ares, m.amin, m.amax, m.afrt, m.scan_rpm};
    const char* keys[] = {"DMIN", "DMAX", "ARES", "AMIN", "AMAX", "AFRT", "SCAN"};
    int k = std::snprintf(ps, sizeof ps, "MODL:%s;", m.model);
    put_sum_line(ps, static_cast<std::size_t>(k));
    for (int i = 0; i < 7; ++i) {
      // The parameter-line sum leaves out the ';' (the manual's variant): written that way.
      k = std::snprintf(ps, sizeof ps, "%s:%u", keys[i], vals[i]);
      const char sum = scip::checksum({ps, static_cast<std::size_t>(k)});
      ps[k] = ';';
      ps[k + 1] = sum;
      put_line(ps, static_cast<std::size_t>(k) + 2);
    }
  } else if (cmd == "II") {
    put_status("00");
    int k = std::snprintf(ps, sizeof ps, "LASR:%s;", laser_ ? "ON" : "OFF");
    put_sum_line(ps, static_cast<std::size_t>(k));
    k = std::snprintf(ps, sizeof ps, "STAT:Sensor works well.;");
    put_sum_line(ps, static_cast<std::size_t>(k));
  } else if (cmd == "BM") {
    put_status(laser_ ? "02" : "00");
    laser_ = true;
  } else if (cmd == "QT") {
    put_status("00");
    streaming_ = false;
    laser_ = false;
  } else if (cmd == "RS") {
    put_status("00");
    streaming_ = laser_ = false;
  } else if (cmd == "TM" && n >= 3) {
    if (line[2] == '0') {
      put_status(time_adjust_ ? "02" : "00");
      time_adjust_ = true;
    } else if (line[2] == '1') {
      if (!time_adjust_) {
        put_status("01");
      } else {
        put_status("00");
        char ts[4];
        scip::encode(sensor_ms(), 4, ts);
        put_sum_line(ts, 4);
      }
    } else if (line[2] == '2') {
      put_status(time_adjust_ ? "00" : "03");
      time_adjust_ = false;
    } else {
      put_status("01");
    }
  } else if ((cmd == "MD" || cmd == "MS" || cmd == "ME" || cmd == "GD" || cmd == "GS" ||
              cmd == "GE")) {
    const bool continuous = line[0] == 'M';
    const std::size_t want = continuous ? 15 : 12;
    std::uint32_t start = 0, end = 0, cluster = 0, interval = 0, scans = 0;
    if (n < want || !digits(line + 2, 4, start) || !digits(line + 6, 4, end) ||
        !digits(line + 10, 2, cluster) ||
        (continuous && (!digits(line + 12, 1, interval) || !digits(line + 13, 2, scans)))) {
      put_status("01");
    } else if (start < cfg_.model.amin || end > cfg_.model.amax || end < start ||
               end - start + 1 > kMaxSteps) {
      put_status("04");
    } else if (!laser_ && !continuous) {
      put_status("10");  // the laser is off
    } else {
      cmd_[0] = line[0];
      cmd_[1] = line[1];
      req_ = {start, end, cluster == 0 ? 1U : cluster, line[1] == 'S' ? 2U : 3U, line[1] == 'E'};
      echo_n_ = std::min(n, sizeof echo_);
      std::memcpy(echo_, line, echo_n_);
      if (continuous) {
        put_status("00");
        put("\n", 1);
        laser_ = true;
        streaming_ = true;
        remaining_ = scans;
        interval_ = interval;
        // Scans are numbered from power-on at the sensor's rate; the next due one streams.
        const core::TimeNs period = static_cast<core::TimeNs>(60e9 / cfg_.model.scan_rpm);
        next_scan_ = static_cast<std::uint64_t>((clock_.now() - boot_) / period) + 1;
        return;
      }
      put_scan(false, 0);
      return;
    }
  } else {
    put_status("0E");  // unknown command: the manual's "0E"-style refusal is not numeric
  }
  put("\n", 1);
}

void SimScipDevice::put_scan(bool continuous_reply, std::uint32_t remaining) {
  const std::uint32_t steps = req_.count();
  const std::uint64_t index = scans_sent_;
  if (source_ != nullptr) {
    source_->scan(index, {mm_, cfg_.model.amax + 1}, {intensity_, cfg_.model.amax + 1});
  }
  if (continuous_reply) {  // a GD's echo went out with the command
    char echo[40];
    std::memcpy(echo, echo_, echo_n_);
    if (echo_n_ >= 15) {  // the echo counts the scans still to come
      echo[13] = static_cast<char>('0' + remaining / 10 % 10);
      echo[14] = static_cast<char>('0' + remaining % 10);
    }
    put_line(echo, echo_n_);
  }
  put_status(continuous_reply ? "99" : "00");
  // The ranges were cast now, as if the whole turn were one instant: the sensor's timestamp is
  // taken at its rear, so it is set that much earlier than the first requested step.
  const scip::SensorModel& m = cfg_.model;
  const double period_ms = 60000.0 / m.scan_rpm;
  const double rear = static_cast<double>(m.afrt) - m.ares / 2.0;
  const auto lead_ms = static_cast<std::int64_t>(
      std::lround((static_cast<double>(req_.start) - rear) / m.ares * period_ms));
  const std::int64_t stamp = static_cast<std::int64_t>(sensor_ms()) - lead_ms;
  const auto wrap = static_cast<std::int64_t>(scip::kTimestampWrap);
  char ts[4];
  scip::encode(static_cast<std::uint32_t>(((stamp % wrap) + wrap) % wrap), 4, ts);
  put_sum_line(ts, 4);
  // Values, 64 characters per line; a value may wrap onto the next line.
  char data[kMaxSteps * 6];
  std::size_t len = 0;
  for (std::uint32_t s = 0; s < steps; ++s) {
    std::uint32_t v = 0xFFFFFFFFU, in = 0;
    for (std::uint32_t c = 0; c < req_.cluster; ++c) {  // a cluster reports its minimum
      const std::uint32_t step = req_.start + s * req_.cluster + c;
      if (step > req_.end) break;
      const std::uint32_t mm = mm_[step] == 0 ? 1 : mm_[step];  // 1: an error code (< DMIN)
      if (mm < v) {
        v = mm;
        in = intensity_[step];
      }
    }
    const std::uint32_t cap = req_.chars == 2 ? 4095 : 262143;
    scip::encode(std::min(v, cap), req_.chars, data + len);
    len += req_.chars;
    if (req_.intensity) {
      scip::encode(std::min<std::uint32_t>(in, 262143), 3, data + len);
      len += 3;
    }
  }
  const bool corrupt = corrupt_ > 0;
  if (corrupt) --corrupt_;
  for (std::size_t off = 0; off < len; off += 64) {
    const std::size_t k = std::min<std::size_t>(64, len - off);
    char line[66];
    std::memcpy(line, data + off, k);
    line[k] = scip::checksum({data + off, k});
    if (corrupt && off == 64) line[k] = static_cast<char>(line[k] == '0' ? '1' : '0');
    put_line(line, k + 1);
  }
  put("\n", 1);
  ++scans_sent_;
  last_scan_time_ = clock_.now();
}

void SimScipDevice::emit_due() {
  if (!streaming_ || silent_) return;
  const core::TimeNs period = static_cast<core::TimeNs>(60e9 / cfg_.model.scan_rpm);
  const auto due = static_cast<std::uint64_t>((clock_.now() - boot_) / period);
  int sent = 0;
  while (next_scan_ <= due && sent < 4) {  // a long stall does not flood the link
    next_scan_ += 1 + interval_;
    std::uint32_t left = 0;
    if (remaining_ > 0) {
      left = remaining_ - 1;
      if (left == 0) streaming_ = false;
      remaining_ = left;
    }
    put_scan(true, left);
    ++sent;
    if (!streaming_) break;
  }
  if (next_scan_ <= due) next_scan_ = due + 1;  // skipped while the host was away
}

std::size_t SimScipDevice::transmit(std::span<std::uint8_t> out) {
  emit_due();
  const std::size_t n = std::min(out.size(), out_size_);
  for (std::size_t i = 0; i < n; ++i) out[i] = out_[(out_head_ + i) % kOut];
  out_head_ = (out_head_ + n) % kOut;
  out_size_ -= n;
  return n;
}

}  // namespace strider::hal::sim
