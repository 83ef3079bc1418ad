#pragma once
// A simulated CANopen CiA 402 motor controller on a CAN bus endpoint (simulated, or SocketCAN in
// the target test bed): NMT slave with boot-up and heartbeat producer, heartbeat consumer of the
// host, expedited SDO server over its object dictionary, configurable RPDO1 / TPDO1 / TPDO2
// mapping, SYNC- or timer-driven TPDOs, EMCY, the power state machine and profile- /
// cyclic-velocity modes. The velocity loop is a first-order lag behind an acceleration-limited
// profile; the encoder integrates it. It is the peer the real master (hal/canopen) talks to in
// simulation.
#include <cstdint>

#include "strider/core/time.hpp"
#include "strider/hal/canopen/protocol.hpp"
#include "strider/hal/sim/sim_can.hpp"
#include "strider/hal/sim/sim_motor.hpp"

namespace strider::hal::sim {

struct SimDriveConfig {
  std::uint8_t node_id = 1;
  double time_constant = 0.08;         // s, velocity loop lag
  double coast_time_constant = 0.15;   // s, wheel run-down with the power stage off
  std::int32_t max_velocity = 400000;  // counts/s, motor limit
};

class SimCia402Drive final : public SimMotorController {
 public:
  struct Pdo {
    std::uint32_t cob_id = canopen::kPdoDisabled;
    std::uint8_t type = 255;  // 1..240: every n-th SYNC; 254 / 255: event timer
    std::uint16_t event_ms = 0;
    std::uint8_t count = 0;
    std::uint32_t map[4] = {0, 0, 0, 0};
    std::uint8_t sync_seen = 0;
    core::TimeNs next_event = 0;
  };
  struct Counters {
    std::uint64_t frames_rx = 0;
    std::uint64_t sdo_requests = 0;
    std::uint64_t sdo_aborts = 0;
    std::uint64_t rpdos = 0;
    std::uint64_t tpdos = 0;
    std::uint64_t emcys = 0;
    std::uint64_t host_heartbeat_timeouts = 0;
    std::uint64_t boots = 0;
  };

  SimCia402Drive() = default;
  void attach(const SimDriveConfig& cfg, CanBus* bus);
  // Power-on (or NMT reset): object dictionary defaults, boot-up message, pre-operational.
  void power_on(core::TimeNs now) override;
  // Handles pending frames, then advances the state machine and the motor by dt seconds.
  // power_stage: the safe-torque-off input (the robot's motor-enable line).
  void step(core::TimeNs now, double dt, bool power_stage) override;

  void set_heartbeat_silenced(bool on) override { silenced_ = on; }
  [[nodiscard]] double velocity() const override { return velocity_; }  // counts/s
  [[nodiscard]] std::int32_t position() const { return static_cast<std::int32_t>(position_); }
  [[nodiscard]] canopen::PowerState power_state() const { return state_; }
  [[nodiscard]] canopen::NmtState nmt_state() const { return nmt_; }
  [[nodiscard]] std::uint8_t node_id() const override { return cfg_.node_id; }
  [[nodiscard]] const Counters& counters() const { return counters_; }
  [[nodiscard]] std::uint16_t statusword() const;

 private:
  void handle(const CanFrame& f, core::TimeNs now);
  void handle_sdo(const CanFrame& f);
  void apply_controlword(std::uint16_t cw);
  bool od_read(std::uint16_t index, std::uint8_t sub, std::uint32_t& value, std::uint8_t& size,
               std::uint32_t& abort) const;
  bool od_write(std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::uint8_t size,
                std::uint32_t& abort);
  bool pdo_write(Pdo& p, bool rx, std::uint8_t sub, std::uint32_t value, std::uint32_t& abort);
  void send_tpdo(const Pdo& p);
  void emcy(std::uint16_t code, core::TimeNs now);
  void fault(std::uint16_t code, core::TimeNs now);
  void send(const CanFrame& f);
  void reset_communication();

  SimDriveConfig cfg_{};
  CanBus* bus_ = nullptr;
  canopen::NmtState nmt_ = canopen::NmtState::kBootUp;
  canopen::PowerState state_ = canopen::PowerState::kSwitchOnDisabled;
  bool voltage_ = true;
  bool silenced_ = false;
  bool sto_reported_ = false;
  std::uint16_t controlword_ = 0;
  std::uint16_t error_code_ = 0;
  std::uint8_t error_register_ = 0;
  std::int8_t mode_ = 0;
  std::int32_t target_ = 0;
  std::uint32_t accel_ = 200000, decel_ = 200000;  // counts/s^2
  std::uint32_t quick_decel_ = 400000;             // counts/s^2, 0x6085
  std::uint16_t heartbeat_ms_ = 0;
  std::uint32_t consumer_ = 0;   // node << 16 | ms
  core::TimeNs host_seen_ = -1;  // consumer armed by the first host heartbeat
  core::TimeNs next_heartbeat_ = 0;
  Pdo rpdo_{};
  Pdo tpdo_[2]{};
  double profile_ = 0.0;   // counts/s, the ramped set point
  double velocity_ = 0.0;  // counts/s, actual
  double position_ = 0.0;  // counts
  Counters counters_{};
};

}  // namespace strider::hal::sim
