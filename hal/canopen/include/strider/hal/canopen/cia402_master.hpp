#pragma once
// A minimal fixed-memory CANopen master for CiA 402 velocity drives, over any CanBus (SocketCAN
// on the robot, SimCanBus in simulation). Per drive it runs a start-up sequence (reset
// communication, wait for the boot-up, configure by expedited SDO: heartbeats, mode, profile
// ramps, RPDO1 = controlword + target velocity, TPDO1 = statusword + velocity actual, TPDO2 =
// position actual, all on SYNC; then NMT start) and the power state machine, one transition at
// a time with a timeout. It produces the host heartbeat (drives configured to watch it stop when
// Strider dies) and SYNC, consumes the drives' heartbeats (a silence faults that drive) and
// EMCY, and re-configures a drive that boots again.
#include <cstdint>
#include <span>

#include "strider/core/status.hpp"
#include "strider/core/time.hpp"
#include "strider/hal/can_bus.hpp"
#include "strider/hal/canopen/protocol.hpp"

namespace strider::hal::canopen {

struct DriveSpec {
  std::uint8_t node_id = 1;
  double counts_per_rad = 1.0;  // encoder counts per wheel radian (gear ratio included)
  int direction = 1;            // -1 for a motor mounted mirrored
};

struct MasterConfig {
  std::uint8_t host_node_id = 100;
  core::TimeNs host_heartbeat_period = core::from_ms(100);
  std::uint16_t drive_heartbeat_ms = 100;  // set in each drive's 0x1017
  core::TimeNs drive_heartbeat_timeout = core::from_ms(350);
  std::uint16_t host_heartbeat_timeout_ms = 350;  // set in each drive's 0x1016
  core::TimeNs sdo_timeout = core::from_ms(100);
  int sdo_retries = 3;
  core::TimeNs boot_timeout = core::from_ms(1000);
  core::TimeNs transition_timeout = core::from_ms(500);
  core::TimeNs feedback_timeout = core::from_ms(100);  // TPDO older than this: no feedback
  std::uint32_t profile_accel = 200000;                // counts/s^2, 0x6083 / 0x6084
  std::int8_t mode = kModeProfileVelocity;
};

// Where a drive is in its life cycle.
enum class DrivePhase : std::uint8_t {
  kWaitBoot,     // reset sent, waiting for the boot-up message
  kConfiguring,  // SDO sequence running
  kEnabling,     // NMT operational, walking the power state machine
  kOperational,  // operation enabled, following targets
  kLost,         // heartbeat silent: treated as failed until it boots or beats again
  kFailed,       // configuration refused (SDO abort) or no boot-up: retried after a pause
};
[[nodiscard]] const char* phase_name(DrivePhase p);

struct DriveStatus {
  DrivePhase phase = DrivePhase::kWaitBoot;
  PowerState power = PowerState::kNotReadyToSwitchOn;
  std::uint16_t statusword = 0;
  double velocity = 0.0;  // wheel rad/s from TPDO1
  double position = 0.0;  // wheel rad from TPDO2, unwrapped
  core::TimeNs feedback_stamp = -1;
  std::uint16_t last_emcy = 0;
  std::uint32_t last_abort = 0;
};

struct MasterCounters {
  std::uint64_t frames_rx = 0;
  std::uint64_t tx_failures = 0;
  std::uint64_t sdo_timeouts = 0;
  std::uint64_t sdo_aborts = 0;
  std::uint64_t sdo_mismatched = 0;  // replies for another object or a request not pending
  std::uint64_t emcy = 0;
  std::uint64_t heartbeat_losses = 0;
  std::uint64_t boots = 0;
  std::uint64_t transition_timeouts = 0;
  std::uint64_t fault_resets = 0;
  std::uint64_t malformed = 0;  // wrong length for their COB-ID
};

class Cia402Master {
 public:
  static constexpr std::size_t kMaxDrives = 8;
  static constexpr std::size_t kMaxSteps = 28;

  [[nodiscard]] core::Status init(CanBus& bus, std::span<const DriveSpec> drives,
                                  const MasterConfig& config);
  // Targets for the next update, wheel rad/s per drive; enable = false holds the drives in
  // "switched on" with zero target (torque off after the ramp).
  void command(std::span<const double> wheel_velocity, bool enable);
  // Receive, time out, advance each drive, send RPDOs, SYNC and the host heartbeat.
  void update(core::TimeNs now);

  [[nodiscard]] std::size_t drive_count() const { return count_; }
  [[nodiscard]] const DriveStatus& status(std::size_t i) const { return drives_[i].status; }
  [[nodiscard]] std::uint8_t node_id(std::size_t i) const { return drives_[i].spec.node_id; }
  // Every drive operation-enabled with fresh feedback.
  [[nodiscard]] bool all_operational(core::TimeNs now) const;
  [[nodiscard]] const MasterCounters& counters() const { return counters_; }

 private:
  struct Step {
    std::uint16_t index;
    std::uint8_t sub;
    std::uint8_t size;
    std::uint32_t value;
  };
  struct Drive {
    DriveSpec spec{};
    DriveStatus status{};
    Step steps[kMaxSteps]{};
    std::size_t step_count = 0;
    std::size_t step = 0;
    int tries = 0;
    bool sdo_pending = false;
    core::TimeNs sdo_sent = 0;
    core::TimeNs phase_since = 0;
    core::TimeNs last_heartbeat = -1;
    core::TimeNs transition_since = 0;
    PowerState transition_from = PowerState::kNotReadyToSwitchOn;
    std::uint16_t controlword = 0;
    double target = 0.0;
    std::int32_t last_raw_position = 0;
    bool have_position = false;
  };

  void enter(Drive& d, DrivePhase p, core::TimeNs now);
  void restart(Drive& d, core::TimeNs now);
  void handle(const CanFrame& f, core::TimeNs now);
  void advance(Drive& d, core::TimeNs now);
  void send(const CanFrame& f);

  CanBus* bus_ = nullptr;
  MasterConfig cfg_{};
  Drive drives_[kMaxDrives]{};
  std::size_t count_ = 0;
  bool enable_ = false;
  bool started_ = false;
  core::TimeNs next_host_heartbeat_ = 0;
  MasterCounters counters_{};
};

}  // namespace strider::hal::canopen
