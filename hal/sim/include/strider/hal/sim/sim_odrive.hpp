#pragma once
// A simulated ODrive axis (CANSimple, firmware 0.5) on a CAN bus endpoint: heartbeat every
// 100 ms, encoder estimates every 10 ms, axis states idle / closed-loop control, velocity
// control with a ramp, clear errors, the e-stop message, and the watchdog that drops the axis
// to idle with an error when set points stop coming. The peer OdriveMaster talks to.
#include <cstdint>

#include "strider/core/time.hpp"
#include "strider/hal/can_bus.hpp"
#include "strider/hal/odrive/cansimple.hpp"
#include "strider/hal/sim/sim_motor.hpp"

namespace strider::hal::sim {

struct SimOdriveConfig {
  std::uint8_t node_id = 0;
  double time_constant = 0.08;  // s, velocity loop lag
  double coast_time_constant = 0.15;
  double vel_ramp = 200.0;     // turns/s^2 (input mode velocity ramp)
  double brake_accel = 400.0;  // turns/s^2 toward a zero set point at the current limit
  double vel_limit = 100.0;    // turns/s
  core::TimeNs watchdog = core::from_ms(500);
};

class SimOdriveAxis final : public SimMotorController {
 public:
  struct Counters {
    std::uint64_t frames_rx = 0, set_points = 0, state_requests = 0, watchdog_trips = 0;
  };
  void attach(const SimOdriveConfig& cfg, CanBus* bus);
  void power_on(core::TimeNs now) override;
  void step(core::TimeNs now, double dt, bool power_stage) override;
  void set_heartbeat_silenced(bool on) override { silenced_ = on; }
  [[nodiscard]] double velocity() const override { return velocity_; }  // motor turns/s
  [[nodiscard]] std::uint8_t node_id() const override { return cfg_.node_id; }
  [[nodiscard]] odrive::AxisState state() const { return state_; }
  [[nodiscard]] std::uint32_t error() const { return error_; }
  [[nodiscard]] const Counters& counters() const { return counters_; }

 private:
  void handle(const CanFrame& f, core::TimeNs now);
  void send(const CanFrame& f);

  SimOdriveConfig cfg_{};
  CanBus* bus_ = nullptr;
  odrive::AxisState state_ = odrive::AxisState::kIdle;
  std::uint32_t error_ = 0;
  bool silenced_ = false;
  bool velocity_mode_ = false;
  double input_ = 0.0, ramped_ = 0.0, velocity_ = 0.0, position_ = 0.0;  // turns, turns/s
  core::TimeNs last_set_point_ = 0, next_heartbeat_ = 0, next_estimate_ = 0;
  Counters counters_{};
};

}  // namespace strider::hal::sim
