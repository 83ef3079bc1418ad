#pragma once
// A minimal fixed-memory CANopen master for CiA 402 velocity drives, over any CanBus (SocketCAN
// on the robot, SimCanBus in simulation). Per drive it runs a start-up sequence (reset
// communication, wait for the boot-up, configure by expedited SDO: heartbeats, mode, profile
// ramps, RPDO1 = controlword + target velocity, TPDO1 = statusword + velocity actual, TPDO2 =
// position actual, all on SYNC; then NMT start) and the power state machine, one transition at
// a time with a timeout. It produces the host heartbeat (drives configured to watch it stop when
// Strider dies) and SYNC, consumes the drives' heartbeats (a silence faults that drive) and
// EMCY, and re-configures a drive that boots again.
#include <atomic>
#include <cstdint>
#include <span>

#include "strider/core/status.hpp"
#include "strider/core/time.hpp"
#include "strider/hal/can_bus.hpp"
#include "strider/hal/canopen/protocol.hpp"
#include "strider/hal/wheel_drives.hpp"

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
  std::uint32_t quick_stop_decel = 400000;             // counts/s^2, 0x6085
  std::int8_t mode = kModeProfileVelocity;
  // true: the master produces SYNC every update and the TPDOs answer it; false: the drives
  // send their TPDOs on an event timer of tpdo_period_ms.
  bool sync = true;
  std::uint16_t tpdo_period_ms = 10;
};

// Where a drive is in its life cycle (kEnabling: NMT operational, walking the power state
// machine; kFailed: an SDO abort, a wrong device type or no boot-up).
using DrivePhase = AxisPhase;
[[nodiscard]] inline const char* phase_name(DrivePhase p) {
  return axis_phase_name(p);
}

struct DriveStatus {
  DrivePhase phase = DrivePhase::kWaitBoot;
  PowerState power = PowerState::kNotReadyToSwitchOn;
  std::uint16_t statusword = 0;
  double velocity = 0.0;  // wheel rad/s from TPDO1
  double position = 0.0;  // wheel rad from TPDO2, unwrapped
  core::TimeNs feedback_stamp = -1;
  core::TimeNs position_stamp = -1;  // TPDO2's receive time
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
  std::uint64_t malformed = 0;                 // wrong length for their COB-ID
  std::uint64_t ignored = 0;                   // RTR, extended or error frames
  std::uint64_t unexpected = 0;                // a COB-ID no configured drive uses
  std::uint64_t nmt_restarts = 0;              // a drive left NMT operational and was started again
  std::uint64_t quick_stops = 0;               // quick-stop requests begun (each a run of cycles)
  std::atomic<std::uint64_t> estop_frames{0};  // frames sent by emergency_stop()
};

class Cia402Master final : public WheelDrives {
 public:
  static constexpr std::size_t kMaxDrives = 8;
  static constexpr std::size_t kMaxSteps = 30;

  [[nodiscard]] core::Status init(CanBus& bus, std::span<const DriveSpec> drives,
                                  const MasterConfig& config);
  // kEnable: operation enabled, following the targets; kDisable: held in "switched on"
  // (no torque) with zero target; kQuickStop: controlword quick stop (the drive ramps down at
  // 0x6085 and drops torque), then held ready to switch on.
  void command(std::span<const double> wheel_velocity, DriveRequest request) override;
  // Receive, time out, advance each drive, send RPDOs, SYNC and the host heartbeat.
  void update(core::TimeNs now) override;
  // RPDO1 with the quick-stop controlword to every drive, at once (thread-safe).
  void emergency_stop() override;
  void release() override;

  [[nodiscard]] std::size_t drive_count() const override { return count_; }
  [[nodiscard]] const DriveStatus& status(std::size_t i) const { return drives_[i].status; }
  [[nodiscard]] std::uint32_t node_id(std::size_t i) const override {
    return drives_[i].spec.node_id;
  }
  [[nodiscard]] AxisStatus axis(std::size_t i) const override;
  [[nodiscard]] bool all_ready(core::TimeNs now, bool enabled) const override;
  [[nodiscard]] std::size_t receive_filters(std::span<CanFilter> out) const override;
  [[nodiscard]] const char* protocol() const override { return "cia402"; }
  // Every drive operation-enabled with fresh feedback.
  [[nodiscard]] bool all_operational(core::TimeNs now) const { return all_ready(now, true); }
  [[nodiscard]] const MasterCounters& counters() const { return counters_; }

 private:
  // One SDO of the start-up sequence: a download of `value`, or (upload) a read whose value
  // must satisfy (read & value_mask) == value.
  struct Step {
    std::uint16_t index;
    std::uint8_t sub;
    std::uint8_t size;
    std::uint32_t value;
    bool upload = false;
    std::uint32_t value_mask = 0;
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
  bool quick_stop_ = false;
  bool started_ = false;
  core::TimeNs next_host_heartbeat_ = 0;
  MasterCounters counters_{};
};

}  // namespace strider::hal::canopen
