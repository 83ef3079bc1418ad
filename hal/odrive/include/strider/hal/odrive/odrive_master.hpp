#pragma once
// ODrive (CANSimple, firmware 0.5) backend of WheelDrives: one axis per wheel. Per axis it waits
// for the heartbeat, clears errors and sets velocity control with the velocity ramp, then asks
// for closed-loop control when motion is enabled and idle otherwise, one request at a time
// with a timeout. Every cycle it sends the velocity set point, which also feeds the axis'
// watchdog (an axis that stops hearing from Strider drops to idle by itself). Heartbeats are
// watched (silence: lost), axis errors and an unexpected idle while enabled are faults.
// ODrive has no CiA 402 quick stop: a quick stop is a zero set point that the axis brakes to
// with its current limit, then idle once the wheels are at rest (the drive layer's request).
#include <atomic>
#include <cstdint>
#include <span>

#include "strider/core/status.hpp"
#include "strider/hal/can_bus.hpp"
#include "strider/hal/odrive/cansimple.hpp"
#include "strider/hal/wheel_drives.hpp"

namespace strider::hal::odrive {

struct AxisSpec {
  std::uint8_t node_id = 0;
  double turns_per_rad = 1.0;  // motor turns per wheel radian (gear ratio / 2 pi)
  int direction = 1;
};

struct OdriveConfig {
  core::TimeNs heartbeat_timeout = core::from_ms(350);  // the axis beats every 100 ms
  core::TimeNs feedback_timeout = core::from_ms(100);   // encoder estimates every 10 ms
  core::TimeNs transition_timeout = core::from_ms(500);
  core::TimeNs retry_pause = core::from_ms(1000);
};

struct OdriveCounters {
  std::uint64_t frames_rx = 0;
  std::uint64_t tx_failures = 0;
  std::uint64_t malformed = 0;   // wrong length, or NaN / infinite estimates
  std::uint64_t ignored = 0;     // RTR, extended or error frames
  std::uint64_t unexpected = 0;  // a node or command this master does not expect
  std::uint64_t heartbeat_losses = 0;
  std::uint64_t axis_errors = 0;      // heartbeats that began reporting an error
  std::uint64_t unexpected_idle = 0;  // idle while closed loop was asked for, no error given
  std::uint64_t transition_timeouts = 0;
  std::uint64_t clear_errors = 0;
  std::uint64_t quick_stops = 0;
  std::atomic<std::uint64_t> estop_frames{0};
};

class OdriveMaster final : public WheelDrives {
 public:
  static constexpr std::size_t kMaxAxes = 8;

  [[nodiscard]] core::Status init(CanBus& bus, std::span<const AxisSpec> axes,
                                  const OdriveConfig& config);
  void command(std::span<const double> wheel_velocity, DriveRequest request) override;
  void update(core::TimeNs now) override;
  void emergency_stop() override;
  void release() override;

  [[nodiscard]] std::size_t drive_count() const override { return count_; }
  [[nodiscard]] std::uint32_t node_id(std::size_t i) const override {
    return axes_[i].spec.node_id;
  }
  [[nodiscard]] AxisStatus axis(std::size_t i) const override { return axes_[i].status; }
  [[nodiscard]] bool all_ready(core::TimeNs now, bool enabled) const override;
  [[nodiscard]] std::size_t receive_filters(std::span<CanFilter> out) const override;
  [[nodiscard]] const char* protocol() const override { return "odrive"; }
  [[nodiscard]] const OdriveCounters& counters() const { return counters_; }
  [[nodiscard]] AxisState reported_state(std::size_t i) const { return axes_[i].state; }

 private:
  struct Axis {
    AxisSpec spec{};
    AxisStatus status{};
    AxisState state = AxisState::kUndefined;
    std::uint32_t error = 0;
    core::TimeNs last_heartbeat = -1;
    core::TimeNs phase_since = 0;
    core::TimeNs requested_at = -1;  // last state request
    AxisState requested = AxisState::kUndefined;
    double target = 0.0;  // wheel rad/s
  };
  void handle(const CanFrame& f, core::TimeNs now);
  void advance(Axis& a, core::TimeNs now);
  void enter(Axis& a, AxisPhase p, core::TimeNs now);
  void request_state(Axis& a, AxisState s, core::TimeNs now);
  void send(const CanFrame& f);

  CanBus* bus_ = nullptr;
  OdriveConfig cfg_{};
  Axis axes_[kMaxAxes]{};
  std::size_t count_ = 0;
  DriveRequest request_ = DriveRequest::kDisable;
  OdriveCounters counters_{};
};

}  // namespace strider::hal::odrive
