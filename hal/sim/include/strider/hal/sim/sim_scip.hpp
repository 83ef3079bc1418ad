#pragma once
// A simulated Hokuyo that speaks SCIP 2.0 on the byte level: it answers VV, PP, II, BM, QT, RS,
// TM0/1/2, GD / GS / GE and MD / MS / ME with the framing, sums and status codes of the manual,
// streams scans from a ScanSource when they are due on its clock, and can misbehave the ways
// real units do: start in SCIP 1.1 or time-adjust mode, come up still streaming from an earlier
// run, go silent, reboot, send garbage or corrupt sums, report unusable parameters.
//
// It moves bytes only (receive / transmit), so a test can wire it to the driver in memory, and
// the wire-level simulation pumps it through a pty pair.
#include <cstdint>
#include <span>

#include "strider/core/rng.hpp"
#include "strider/hal/clock.hpp"
#include "strider/hal/scip/scip.hpp"

namespace strider::hal::sim {

// Produces scan k (ranges in mm per step AMIN..AMAX, 0 for no return; intensities optional).
class ScanSource {
 public:
  virtual ~ScanSource() = default;
  virtual void scan(std::uint64_t index, std::span<std::uint32_t> mm,
                    std::span<std::uint32_t> intensity) = 0;
};

struct SimScipConfig {
  scip::SensorModel model{};       // defaults to the UTM-30LX's in the constructor when empty
  std::uint32_t time_base_ms = 0;  // the sensor clock at power-on (to test the 2^24 wrap)
  bool start_scip11 = false;
  bool start_time_adjust = false;
  bool start_streaming = false;  // an earlier run left an MD stream going
  std::uint64_t seed = 7;
};

class SimScipDevice {
 public:
  static constexpr std::size_t kMaxSteps = 1440;
  SimScipDevice(const SimScipConfig& cfg, const Clock& clock, ScanSource* source);

  void receive(std::span<const std::uint8_t> bytes);  // from the host
  // Emits what is due (scans) and copies up to out.size() pending bytes; returns the count.
  std::size_t transmit(std::span<std::uint8_t> out);

  // Faults.
  void set_silent(bool on) { silent_ = on; }  // neither answers nor streams
  void reboot();                              // forgets the stream, laser off, clock restarts
  void inject_garbage(std::size_t bytes);
  void corrupt_next_scans(std::uint32_t n) { corrupt_ = n; }
  void set_model(const scip::SensorModel& m) { cfg_.model = m; }

  [[nodiscard]] bool streaming() const { return streaming_; }
  [[nodiscard]] bool laser_on() const { return laser_; }
  [[nodiscard]] std::uint64_t scans_sent() const { return scans_sent_; }
  [[nodiscard]] std::uint64_t commands() const { return commands_; }
  [[nodiscard]] std::uint32_t sensor_ms() const;
  // The host time of the last scan's data (when its ranges were cast).
  [[nodiscard]] core::TimeNs last_scan_time() const { return last_scan_time_; }

 private:
  void command(const char* line, std::size_t n);
  void put(const char* s, std::size_t n);
  void put_line(const char* s, std::size_t n);  // + LF
  void put_status(const char* code);            // "00" + sum + LF
  void put_sum_line(const char* s, std::size_t n);
  void put_scan(bool continuous_reply, std::uint32_t remaining);
  void emit_due();

  SimScipConfig cfg_;
  const Clock& clock_;
  ScanSource* source_;
  core::Rng rng_;
  // Host bytes, one command line at a time.
  char in_[160] = {};
  std::size_t in_n_ = 0;
  // Outgoing bytes: a fixed ring (a slow host loses the oldest, as a tty would overrun).
  static constexpr std::size_t kOut = 1 << 16;
  std::uint8_t out_[kOut] = {};
  std::size_t out_head_ = 0, out_size_ = 0;
  std::uint64_t overruns_ = 0;
  // State.
  bool scip2_ = true;
  bool time_adjust_ = false;
  bool laser_ = false;
  bool streaming_ = false;
  bool silent_ = false;
  core::TimeNs boot_ = 0;
  // The active scan command.
  char cmd_[2] = {'M', 'D'};
  scip::ScanRequest req_{};
  std::uint32_t remaining_ = 0;  // 0: forever
  std::uint32_t interval_ = 0;
  char echo_[32] = {};
  std::size_t echo_n_ = 0;
  std::uint64_t next_scan_ = 0;  // index of the next scan to stream
  std::uint32_t corrupt_ = 0;
  std::uint64_t scans_sent_ = 0;
  std::uint64_t commands_ = 0;
  core::TimeNs last_scan_time_ = 0;
  std::uint32_t mm_[kMaxSteps] = {};
  std::uint32_t intensity_[kMaxSteps] = {};
};

}  // namespace strider::hal::sim
