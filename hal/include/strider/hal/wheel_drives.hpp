#pragma once
// The wheel motor controllers on one CAN bus, whatever protocol they speak (CANopen CiA 402,
// ODrive CANSimple): the drive layer above sees wheel speeds in rad/s, a request per cycle and
// per-axis state, never protocol bytes.
#include <cstddef>
#include <cstdint>
#include <span>

#include "strider/core/time.hpp"
#include "strider/hal/can_bus.hpp"

namespace strider::hal {

// What the drive layer asks of every axis this cycle.
enum class DriveRequest : std::uint8_t {
  kDisable,    // no torque (held in a ready state, targets zero)
  kEnable,     // follow the wheel targets
  kQuickStop,  // stop at the drives' quick-stop deceleration, then hold without torque
};

// Where one axis is in its life cycle.
enum class AxisPhase : std::uint8_t {
  kWaitBoot,     // waiting for the controller to announce itself
  kConfiguring,  // start-up configuration running
  kEnabling,     // configured, walking toward the requested power state
  kOperational,  // following targets (or held ready when disabled)
  kFault,        // the controller reports a fault (being reset)
  kLost,         // heartbeat silent: treated as failed until it boots or beats again
  kFailed,       // configuration refused or no boot: retried after a pause
};
[[nodiscard]] inline const char* axis_phase_name(AxisPhase p) {
  switch (p) {
    case AxisPhase::kWaitBoot:
      return "waiting for boot-up";
    case AxisPhase::kConfiguring:
      return "configuring";
    case AxisPhase::kEnabling:
      return "enabling";
    case AxisPhase::kOperational:
      return "operational";
    case AxisPhase::kFault:
      return "fault";
    case AxisPhase::kLost:
      return "lost (heartbeat)";
    case AxisPhase::kFailed:
      return "failed";
  }
  return "?";
}

struct AxisStatus {
  AxisPhase phase = AxisPhase::kWaitBoot;
  bool enabled = false;   // producing torque and following targets
  double velocity = 0.0;  // wheel rad/s
  double position = 0.0;  // wheel rad, unwrapped, from the encoder
  core::TimeNs feedback_stamp = -1;
  // When the position was measured: its frame's receive time (the kernel's stamp on Linux; on
  // a SYNC-driven CANopen bus within one bus transfer of the SYNC the drive sampled at), not
  // when the master read it, up to a control cycle later. Odometry is stamped with it.
  core::TimeNs position_stamp = -1;
  std::uint32_t fault_code = 0;  // protocol specific (CiA 402 EMCY / 0x603F, ODrive axis error)
};

// One kernel or bus receive filter: a frame passes when (id & mask) == (filter.id & mask).
struct CanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;
};

class WheelDrives {
 public:
  virtual ~WheelDrives() = default;
  // Targets for the next update, wheel rad/s per axis (in the order the axes were given).
  virtual void command(std::span<const double> wheel_velocity, DriveRequest request) = 0;
  // Receive, time out, advance every axis and send this cycle's frames.
  virtual void update(core::TimeNs now) = 0;
  // The e-stop fast path: sends every axis its stop frame now, from any thread, without
  // touching the state update() owns. The next update() continues the stop.
  virtual void emergency_stop() = 0;
  // Leaving: every axis without torque and quiet (CiA 402: disable voltage, then NMT
  // pre-operational, so PDOs stop; ODrive: zero set point, idle). From the control thread.
  virtual void release() = 0;

  [[nodiscard]] virtual std::size_t drive_count() const = 0;
  [[nodiscard]] virtual std::uint32_t node_id(std::size_t i) const = 0;
  [[nodiscard]] virtual AxisStatus axis(std::size_t i) const = 0;
  // Every axis operational, enabled if `enabled`, with feedback fresher than the timeout.
  [[nodiscard]] virtual bool all_ready(core::TimeNs now, bool enabled) const = 0;
  // The receive filters that pass every frame this protocol's axes send (for SocketCAN).
  [[nodiscard]] virtual std::size_t receive_filters(std::span<CanFilter> out) const = 0;
  [[nodiscard]] virtual const char* protocol() const = 0;
};

}  // namespace strider::hal
