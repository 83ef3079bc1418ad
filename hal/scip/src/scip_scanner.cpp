#include "strider/hal/scip/scip_scanner.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace strider::hal::scip {
namespace {

constexpr double kTwoPi = 6.283185307179586;

bool is(const Reply& r, const char* cmd) {
  return r.command[0] == cmd[0] && r.command[1] == cmd[1];
}

}  // namespace

const char* to_string(ScipState s) {
  switch (s) {
    case ScipState::kClosed:
      return "closed";
    case ScipState::kStopping:
      return "stopping";
    case ScipState::kDraining:
      return "draining";
    case ScipState::kVersion:
      return "version";
    case ScipState::kParameters:
      return "parameters";
    case ScipState::kInfo:
      return "info";
    case ScipState::kTimeSync:
      return "time sync";
    case ScipState::kLaserOn:
      return "laser on";
    case ScipState::kStarting:
      return "starting";
    case ScipState::kStreaming:
      return "streaming";
  }
  return "?";
}

ScipScanner::ScipScanner(const ScipScannerConfig& cfg, ByteStream& link, const Clock& clock)
    : cfg_(cfg),
      link_(link),
      clock_(clock),
      backoff_(cfg.backoff_min),
      sensor_clock_(DeviceClockConfig{2e-4,
                                      static_cast<core::TimeNs>(kTimestampWrap) * core::kNsPerMs,
                                      core::from_seconds(1.0)}),
      arrival_clock_(DeviceClockConfig{2e-4, 0, core::from_seconds(1.0)}) {}

bool ScipScanner::init(core::Arena& arena, const LaserScannerInfo& expected) {
  info_ = expected;
  if (cfg_.expected_steps != 0) cfg_.expected_steps = expected.steps;
  const std::size_t n = expected.steps;
  return n > 0 && ranges_.init(arena, n) && ranges_.resize(n) && work_ranges_.init(arena, n) &&
         work_ranges_.resize(n) && intensities_.init(arena, n) && intensities_.resize(n) &&
         work_intensities_.init(arena, n) && work_intensities_.resize(n) &&
         tm_samples_.init(arena, std::max<std::uint32_t>(1, cfg_.time_sync_samples));
}

void ScipScanner::send(const char* text) {
  const std::size_t n = std::strlen(text);
  if (!link_.write({reinterpret_cast<const std::uint8_t*>(text), n}).is_ok()) {
    lose_link(clock_.now(), "write failed");
  }
}

void ScipScanner::expect(ScipState s, const char cmd[3], core::TimeNs now) {
  state_ = s;
  expected_[0] = cmd[0];
  expected_[1] = cmd[1];
  deadline_ = now + cfg_.reply_timeout;
}

void ScipScanner::lose_link(core::TimeNs now, const char* why) {
  ++counters_.link_lost;
  last_error_ = why;
  link_.close();
  state_ = ScipState::kClosed;
  next_open_ = now + backoff_;
  backoff_ = std::min(backoff_ * 2, cfg_.backoff_max);
}

void ScipScanner::restart(core::TimeNs now, const char* why) {
  ++counters_.restarts;
  last_error_ = why;
  lines_.reset();
  replies_.reset();
  tries_ = 0;
  send("QT\n");
  if (state_ != ScipState::kClosed) expect(ScipState::kStopping, "QT", now);
}

void ScipScanner::poll() {
  const core::TimeNs now = clock_.now();
  if (state_ == ScipState::kClosed) {
    if (now < next_open_) return;
    if (!link_.open().is_ok()) {
      ++counters_.open_failures;
      last_error_ = "open failed";
      next_open_ = now + backoff_;
      backoff_ = std::min(backoff_ * 2, cfg_.backoff_max);
      return;
    }
    link_.flush();
    lines_.reset();
    replies_.reset();
    tries_ = 0;
    last_byte_ = now;
    expect(ScipState::kStopping, "QT", now);
    send("QT\n");  // stops a stream an earlier run left going
    if (state_ == ScipState::kClosed) return;
  }
  std::uint8_t buf[1024];
  for (int reads = 0; reads < 32 && state_ != ScipState::kClosed; ++reads) {
    std::size_t n = 0;
    if (!link_.read(buf, n).is_ok()) {
      lose_link(now, "link lost");
      return;
    }
    if (n == 0) break;
    // The receive time after the read (the arrival-drift filter needs a time no earlier than
    // the bytes' arrival; one taken before the read is not, if the thread was preempted).
    const core::TimeNs rx = clock_.now();
    last_byte_ = rx;
    if (state_ == ScipState::kDraining) continue;  // a stale stream: thrown away
    for (std::size_t i = 0; i < n && state_ != ScipState::kClosed; ++i) {
      std::string_view line;
      if (!lines_.push(static_cast<char>(buf[i]), line)) continue;
      if (replies_.push(line, reply_)) on_reply(reply_, rx);
    }
  }
  counters_.lines_too_long = lines_.too_long();
  if (state_ == ScipState::kClosed) return;
  if (state_ == ScipState::kDraining) {
    if (now - last_byte_ >= cfg_.quiet_time) {
      lines_.reset();
      replies_.reset();
      expect(ScipState::kVersion, "VV", now);
      send("VV\n");
    }
    return;
  }
  if (state_ == ScipState::kStreaming) {
    const core::TimeNs silence = 3 * info_.scan_period + core::from_ms(200);
    if (now - last_scan_ > silence) {
      ++counters_.silences;
      restart(now, "no scan from the sensor");
    }
    return;
  }
  if (now > deadline_) {
    ++counters_.timeouts;
    if (++tries_ > 3) {
      lose_link(now, "no reply from the sensor");
      return;
    }
    // Repeat the step (QT again for the first ones).
    char cmd[4] = {expected_[0], expected_[1], '\n', '\0'};
    if (state_ == ScipState::kStarting) {
      start_scanning(now);
    } else if (state_ == ScipState::kTimeSync) {
      expect(ScipState::kTimeSync, "TM", now);
      send("TM0\n");
    } else {
      deadline_ = now + cfg_.reply_timeout;
      send(cmd);
    }
  }
}

void ScipScanner::start_scanning(core::TimeNs now) {
  char cmd[48];
  const std::size_t n = format_scan_command(request_, cfg_.continuous, 0, 0, cmd, sizeof cmd);
  if (n == 0) {
    lose_link(now, "scan command does not fit");
    return;
  }
  expect(ScipState::kStarting, cfg_.continuous ? "M?" : "G?", now);
  expected_[1] = cmd[1];
  send(cmd);
}

void ScipScanner::on_reply(const Reply& r, core::TimeNs now) {
  const bool expected = r.command[0] == expected_[0] && r.command[1] == expected_[1];
  if (state_ == ScipState::kStopping) {
    if (!is(r, "QT")) {
      ++counters_.stale_replies;  // the tail of an old stream
      return;
    }
    if (r.kind == StatusKind::kScip11) {
      ++counters_.scip11_switches;
      send("SCIP2.0\n");
      send("QT\n");
      deadline_ = now + cfg_.reply_timeout;
      return;
    }
    if (r.kind == StatusKind::kTimeAdjust) {
      ++counters_.time_adjust_exits;
      send("TM2\n");
      send("QT\n");
      deadline_ = now + cfg_.reply_timeout;
      return;
    }
    if (r.kind != StatusKind::kOk) {
      ++counters_.bad_status;
      return;  // the timeout repeats QT
    }
    state_ = ScipState::kDraining;
    last_byte_ = now;
    return;
  }
  if (state_ == ScipState::kStreaming) {
    on_scan(r, now);
    return;
  }
  if (!expected) {
    // Replies to SCIP2.0 / TM2 sent while stopping, or leftovers: not what this step awaits.
    ++counters_.stale_replies;
    return;
  }
  if (r.kind == StatusKind::kHardware) {
    ++counters_.hardware_faults;
    restart(now, "sensor reports a hardware fault");
    return;
  }
  switch (state_) {
    case ScipState::kVersion:
      if (!parse_version(r, version_).is_ok()) {
        ++counters_.bad_status;
        restart(now, "VV reply unusable");
        return;
      }
      expect(ScipState::kParameters, "PP", now);
      send("PP\n");
      return;
    case ScipState::kParameters: {
      const core::Status st = parse_parameters(r, model_);
      if (!st.is_ok()) {
        ++counters_.bad_status;
        // A sensor that reports unusable parameters will not improve by asking again soon.
        lose_link(now, st.message());
        return;
      }
      request_.start = cfg_.start_step != 0 || cfg_.end_step != 0 ? cfg_.start_step : model_.amin;
      request_.end = cfg_.start_step != 0 || cfg_.end_step != 0 ? cfg_.end_step : model_.amax;
      request_.cluster = 1;
      request_.chars = 3;
      request_.intensity = cfg_.intensity;
      // expected_steps 0 takes whatever the sensor measures, up to the buffers' size.
      const bool steps_ok = cfg_.expected_steps == 0 ? request_.count() <= ranges_.size()
                                                     : request_.count() == cfg_.expected_steps;
      if (!steps_ok || request_.end > model_.amax || request_.start < model_.amin) {
        ++counters_.bad_status;
        lose_link(now, "PP: the sensor's steps differ from the robot file's");
        return;
      }
      const double step = kTwoPi / model_.ares;
      info_.steps = request_.count();
      info_.angle_min =
          static_cast<float>((static_cast<double>(request_.start) - model_.afrt) * step);
      info_.angle_increment = static_cast<float>(step);
      info_.range_min = static_cast<float>(model_.dmin * 1e-3);
      info_.range_max = static_cast<float>(model_.dmax * 1e-3);
      info_.scan_period = static_cast<core::TimeNs>(60e9 / model_.scan_rpm);
      info_.time_increment = info_.scan_period / model_.ares;
      info_.has_intensities = cfg_.intensity;
      // The timestamp is taken at the rear of the sensor (half a turn from the front step).
      const double rear = static_cast<double>(model_.afrt) - model_.ares / 2.0;
      rear_offset_ = static_cast<core::TimeNs>((request_.start - rear) / model_.ares *
                                               static_cast<double>(info_.scan_period));
      expect(ScipState::kInfo, "II", now);
      send("II\n");
      return;
    }
    case ScipState::kInfo:
      // II is informational (LASR, STAT); a model that refuses it still scans.
      tm_samples_.clear();
      if (cfg_.time_sync_samples == 0) {
        expect(ScipState::kLaserOn, "BM", now);
        send("BM\n");
        return;
      }
      expect(ScipState::kTimeSync, "TM", now);
      send("TM0\n");
      return;
    case ScipState::kTimeSync: {
      if (r.kind != StatusKind::kOk) {
        ++counters_.bad_status;
        restart(now, "TM refused");
        return;
      }
      const char sub = r.echo.size() > 2 ? r.echo[2] : '?';
      if (sub == '1') {
        std::uint32_t ms = 0;
        const std::string_view l = r.line(0);
        if (r.bad_sums == 0 && l.size() == 4 && decode(l, ms)) {
          const core::TimeNs mid = tm_sent_ + (now - tm_sent_) / 2;
          (void)tm_samples_.push_back(mid - static_cast<core::TimeNs>(ms) * core::kNsPerMs);
        } else {
          ++counters_.bad_timestamp;
        }
      }
      if (sub == '2') {
        // The median of the round trips: one slow answer does not move it.
        std::sort(tm_samples_.begin(), tm_samples_.end());
        if (!tm_samples_.empty()) tm_offset_ = tm_samples_[tm_samples_.size() / 2];
        expect(ScipState::kLaserOn, "BM", now);
        send("BM\n");
        return;
      }
      if (tm_samples_.size() < cfg_.time_sync_samples && (sub == '0' || sub == '1')) {
        tm_sent_ = clock_.now();
        deadline_ = now + cfg_.reply_timeout;
        send("TM1\n");
      } else {
        deadline_ = now + cfg_.reply_timeout;
        send("TM2\n");
      }
      return;
    }
    case ScipState::kLaserOn:
      if (r.kind != StatusKind::kOk) {
        ++counters_.bad_status;
        restart(now, "BM refused (laser malfunction?)");
        return;
      }
      start_scanning(now);
      return;
    case ScipState::kStarting:
      if (r.kind == StatusKind::kOk && cfg_.continuous) {  // MD acknowledged; scans follow
        state_ = ScipState::kStreaming;
        last_scan_ = now;
        bad_run_ = 0;
        backoff_ = cfg_.backoff_min;
        ++counters_.connects;
        sensor_clock_.reset();
        wrap_base_ = 0;
        arrivals_ = 0;
        arrival_clock_.reset();
        return;
      }
      if (r.kind == StatusKind::kOk && !cfg_.continuous) {  // the GD scan itself
        state_ = ScipState::kStreaming;
        ++counters_.connects;
        backoff_ = cfg_.backoff_min;
        sensor_clock_.reset();
        wrap_base_ = 0;
        arrivals_ = 0;
        arrival_clock_.reset();
        last_scan_ = now;
        on_scan(r, now);
        return;
      }
      ++counters_.bad_status;
      restart(now, "scan command refused");
      return;
    default:
      return;
  }
}

void ScipScanner::on_scan(const Reply& r, core::TimeNs now) {
  if (r.command[0] != expected_[0] || r.command[1] != expected_[1]) {
    ++counters_.stale_replies;
    return;
  }
  if (r.kind == StatusKind::kHardware || r.kind == StatusKind::kStopped) {
    ++counters_.hardware_faults;
    restart(now, "sensor stopped the stream");
    return;
  }
  std::uint32_t ms = 0;
  const ScanError e =
      decode_scan(r, request_, model_, ms, {work_ranges_.data(), work_ranges_.size()},
                  {work_intensities_.data(), work_intensities_.size()});
  if (e != ScanError::kNone) {
    switch (e) {
      case ScanError::kChecksum:
        ++counters_.bad_checksum;
        break;
      case ScanError::kCharacter:
        ++counters_.bad_character;
        break;
      case ScanError::kTimestamp:
        ++counters_.bad_timestamp;
        break;
      case ScanError::kStatus:
        ++counters_.bad_status;
        break;
      default:
        ++counters_.bad_length;
        break;
    }
    // Framing realigns at the next empty line; only a run of bad scans restarts the stream.
    if (++bad_run_ >= cfg_.max_bad_scans) {
      bad_run_ = 0;
      restart(now, "corrupt scans: stream restarted");
    } else if (!cfg_.continuous) {
      start_scanning(now);
      state_ = ScipState::kStreaming;
    }
    return;
  }
  bad_run_ = 0;
  last_scan_ = now;
  const core::TimeNs raw = static_cast<core::TimeNs>(ms) * core::kNsPerMs;
  const core::TimeNs device = sensor_clock_.unwrap(raw);
  if (device - raw != wrap_base_) {
    ++counters_.timestamp_wraps;
    wrap_base_ = device - raw;
  }
  // Drift since the sync: how far the arrival offset has moved from its early minimum.
  arrival_clock_.observe(device, now);
  if (++arrivals_ == 16) arrival_base_ = arrival_clock_.offset();
  const core::TimeNs drift = arrivals_ >= 16 ? arrival_clock_.offset() - arrival_base_ : 0;
  scan_stamp_ = device + tm_offset_ + drift + rear_offset_;
  const std::size_t n = request_.count();
  std::copy_n(work_ranges_.data(), n, ranges_.data());
  if (cfg_.intensity) std::copy_n(work_intensities_.data(), n, intensities_.data());
  if (scan_fresh_) ++counters_.scans_unread;
  scan_fresh_ = true;
  ++scan_sequence_;
  ++counters_.scans;
  if (!cfg_.continuous) {
    start_scanning(now);  // the next GD
    state_ = ScipState::kStreaming;
  }
}

core::Status ScipScanner::read_scan(LaserScan& scan) {
  if (ranges_.size() == 0) return {core::StatusCode::kUnavailable, "scip scanner not initialised"};
  poll();
  if (!scan_fresh_) {
    if (state_ != ScipState::kStreaming) return {core::StatusCode::kNotConnected, last_error_};
    return core::Status::no_data();
  }
  const std::size_t n = std::min<std::size_t>(scan.ranges.size(), request_.count());
  std::copy_n(ranges_.data(), n, scan.ranges.data());
  if (cfg_.intensity && scan.intensities.size() >= n) {
    std::copy_n(intensities_.data(), n, scan.intensities.data());
  }
  scan.count = static_cast<std::uint32_t>(n);
  scan.stamp = scan_stamp_;
  scan.sequence = scan_sequence_;
  scan_fresh_ = false;
  return core::Status::ok();
}

}  // namespace strider::hal::scip
