#pragma once
// A Hokuyo SCIP 2.0 scanner behind the LaserScanner interface, over any ByteStream (the tty of a
// USB model, TCP to an Ethernet model, libusb bulk endpoints, or a simulation's pty).
//
// Connection state machine, one step per poll(), never blocking:
//   closed -> QT (stop a stale stream; from SCIP 1.1 send "SCIP2.0", from time-adjust mode
//   "TM2") -> drain until the link is quiet -> VV -> PP (checked against the robot file) -> II
//   -> TM0, TM1 x N, TM2 (the sensor-to-host offset: median of the round trips) -> BM -> MD
//   (continuous) or GD (polled) -> streaming.
// A reply timeout, a bad status, repeated corrupt scans or a silent stream restart it; a lost
// link is closed and reopened with exponential back-off. Every failure kind has a counter.
//
// Time: the 24-bit millisecond timestamp is unwrapped, mapped with the TM offset plus the drift
// seen since (DeviceClock on the receive times), and moved from the sensor's rear (where the
// timestamp is taken) to the first requested step.
#include <cstdint>

#include "strider/core/arena.hpp"
#include "strider/core/fixed_vector.hpp"
#include "strider/hal/byte_stream.hpp"
#include "strider/hal/clock.hpp"
#include "strider/hal/device_clock.hpp"
#include "strider/hal/laser_scanner.hpp"
#include "strider/hal/scip/scip.hpp"

namespace strider::hal::scip {

struct ScipScannerConfig {
  // From the robot file; PP must agree. 0: whatever the sensor measures (AMIN..AMAX), up to
  // the steps init() sized the buffers for (a bench check of an unknown model).
  std::uint32_t expected_steps = 1081;
  std::uint32_t start_step = 0;  // 0 and 0: AMIN..AMAX
  std::uint32_t end_step = 0;
  bool intensity = false;               // ME instead of MD
  bool continuous = true;               // MD stream; false: one GD per scan
  std::uint32_t time_sync_samples = 8;  // TM1 round trips (0: no TM exchange)
  core::TimeNs reply_timeout = core::from_ms(1000);
  core::TimeNs quiet_time = core::from_ms(60);  // the drain ends after this long without bytes
  core::TimeNs backoff_min = core::from_ms(200);
  core::TimeNs backoff_max = core::from_seconds(5.0);
  std::uint32_t max_bad_scans = 3;  // consecutive corrupt scans before a restart
};

enum class ScipState : std::uint8_t {
  kClosed,
  kStopping,
  kDraining,
  kVersion,
  kParameters,
  kInfo,
  kTimeSync,
  kLaserOn,
  kStarting,
  kStreaming,
};
[[nodiscard]] const char* to_string(ScipState s);

struct ScipCounters {
  std::uint64_t scans = 0;
  std::uint64_t scans_unread = 0;  // overwritten before read_scan took them
  std::uint64_t bad_checksum = 0;
  std::uint64_t bad_length = 0;
  std::uint64_t bad_character = 0;
  std::uint64_t bad_timestamp = 0;
  std::uint64_t bad_status = 0;  // malformed or unexpected status lines
  std::uint64_t hardware_faults = 0;
  std::uint64_t stale_replies = 0;  // replies to commands not in flight (an old stream)
  std::uint64_t lines_too_long = 0;
  std::uint64_t timeouts = 0;
  std::uint64_t silences = 0;  // no scan while streaming
  std::uint64_t restarts = 0;
  std::uint64_t link_lost = 0;
  std::uint64_t open_failures = 0;
  std::uint64_t connects = 0;  // reached streaming
  std::uint64_t scip11_switches = 0;
  std::uint64_t time_adjust_exits = 0;
  std::uint64_t timestamp_wraps = 0;
};

class ScipScanner final : public LaserScanner {
 public:
  ScipScanner(const ScipScannerConfig& cfg, ByteStream& link, const Clock& clock);
  // Buffers for one scan; info() is the robot file's until PP confirms or refines it.
  [[nodiscard]] bool init(core::Arena& arena, const LaserScannerInfo& expected);
  [[nodiscard]] const LaserScannerInfo& info() const override { return info_; }
  // Polls, then hands over the newest complete scan not yet read.
  [[nodiscard]] core::Status read_scan(LaserScan& scan) override;
  void poll();

  [[nodiscard]] ScipState state() const { return state_; }
  [[nodiscard]] const ScipCounters& counters() const { return counters_; }
  [[nodiscard]] const SensorModel& model() const { return model_; }
  [[nodiscard]] const VersionInfo& version() const { return version_; }
  [[nodiscard]] const char* last_error() const { return last_error_; }
  [[nodiscard]] core::TimeNs time_offset() const { return tm_offset_; }

 private:
  void send(const char* text);
  void restart(core::TimeNs now, const char* why);
  void lose_link(core::TimeNs now, const char* why);
  void expect(ScipState s, const char cmd[3], core::TimeNs now);
  void on_reply(const Reply& r, core::TimeNs now);
  void on_scan(const Reply& r, core::TimeNs now);
  void start_scanning(core::TimeNs now);

  ScipScannerConfig cfg_;
  ByteStream& link_;
  const Clock& clock_;
  LineAssembler lines_;
  ReplyParser replies_;
  Reply reply_{};
  LaserScannerInfo info_{};
  SensorModel model_{};
  VersionInfo version_{};
  ScanRequest request_{};
  ScipState state_ = ScipState::kClosed;
  ScipCounters counters_;
  char expected_[3] = {};
  const char* last_error_ = "";
  core::TimeNs deadline_ = 0;
  core::TimeNs last_byte_ = 0;
  core::TimeNs next_open_ = 0;
  core::TimeNs backoff_ = 0;
  core::TimeNs last_scan_ = 0;
  std::uint32_t tries_ = 0;
  std::uint32_t bad_run_ = 0;
  // Time sync.
  core::FixedVector<core::TimeNs> tm_samples_;
  core::TimeNs tm_sent_ = 0;
  core::TimeNs tm_offset_ = 0;
  DeviceClock sensor_clock_;   // unwraps the 24-bit timestamp
  DeviceClock arrival_clock_;  // drift of the receive times since the sync
  std::uint32_t arrivals_ = 0;
  core::TimeNs wrap_base_ = 0;
  core::TimeNs arrival_base_ = 0;
  core::TimeNs rear_offset_ = 0;          // from the timestamp to the first requested step
  core::FixedVector<float> work_ranges_;  // a scan being decoded (a bad one never lands)
  core::FixedVector<float> work_intensities_;
  // The newest scan.
  core::FixedVector<float> ranges_;
  core::FixedVector<float> intensities_;
  core::TimeNs scan_stamp_ = 0;
  std::uint32_t scan_sequence_ = 0;
  bool scan_fresh_ = false;
};

}  // namespace strider::hal::scip
