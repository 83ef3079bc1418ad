#pragma once
// Maps a sensor's own clock onto the host's monotonic clock.
//
// Each sample gives offset = host receive time - device time, which is the true offset plus a
// non-negative transport delay. The estimate follows the smallest such offset: it drops at once to
// a lower sample and may rise by at most `max_drift` (clock-rate difference, e.g. 2e-4 for 200
// ppm) per device second, so delay spikes do not move it and a real drift in either direction is
// tracked. A device clock that jumps backwards by more than `reboot_threshold` is a restart.
//
// Device counters that wrap (SCIP's 24-bit milliseconds, MAVLink's 32-bit time_boot_ms) are
// unwrapped here into a 64-bit time: give `wrap` as the counter's period in nanoseconds.
#include <cstdint>

#include "strider/core/time.hpp"

namespace strider::hal {

struct DeviceClockConfig {
  double max_drift = 2e-4;
  core::TimeNs wrap = 0;  // 0: the device time does not wrap
  core::TimeNs reboot_threshold = core::from_seconds(1.0);
};

class DeviceClock {
 public:
  explicit DeviceClock(const DeviceClockConfig& cfg = {}) : cfg_(cfg) {}

  // Unwraps a raw device time (ns, already scaled) into a monotonic device time.
  [[nodiscard]] core::TimeNs unwrap(core::TimeNs raw) {
    if (!have_raw_) {
      have_raw_ = true;
      last_raw_ = raw;
      base_ = 0;
      return raw;
    }
    if (cfg_.wrap > 0 && raw < last_raw_ && last_raw_ - raw > cfg_.wrap / 2) base_ += cfg_.wrap;
    last_raw_ = raw;
    return base_ + raw;
  }

  // Feeds one sample (device time unwrapped, host receive time); returns the host time of the
  // device time.
  core::TimeNs observe(core::TimeNs device, core::TimeNs host_rx) {
    const core::TimeNs offset = host_rx - device;
    if (!have_offset_ || device + cfg_.reboot_threshold < last_device_) {
      if (have_offset_) ++restarts_;
      have_offset_ = true;
      offset_ = offset;
    } else {
      const double dt = core::to_seconds(device - last_device_);
      const auto allowance = static_cast<core::TimeNs>(cfg_.max_drift * (dt > 0 ? dt : 0.0) * 1e9);
      const core::TimeNs ceiling = offset_ + allowance;
      offset_ = offset < ceiling ? offset : ceiling;
    }
    last_device_ = device;
    return device + offset_;
  }

  // Sets the offset from an external measurement (SCIP's TM round trips).
  void set_offset(core::TimeNs offset) {
    offset_ = offset;
    have_offset_ = true;
  }
  void reset() {
    have_offset_ = false;
    have_raw_ = false;
  }
  [[nodiscard]] core::TimeNs to_host(core::TimeNs device) const { return device + offset_; }
  [[nodiscard]] core::TimeNs offset() const { return offset_; }
  [[nodiscard]] bool synced() const { return have_offset_; }
  [[nodiscard]] std::uint64_t restarts() const { return restarts_; }

 private:
  DeviceClockConfig cfg_;
  bool have_offset_ = false;
  bool have_raw_ = false;
  core::TimeNs offset_ = 0;
  core::TimeNs last_device_ = 0;
  core::TimeNs last_raw_ = 0;
  core::TimeNs base_ = 0;
  std::uint64_t restarts_ = 0;
};

}  // namespace strider::hal
