#pragma once
// What the simulated plant needs of a simulated motor controller, whatever protocol it speaks
// on the bus: power-on, a physics step, the motor's speed in the controller's native unit
// (encoder counts/s for CiA 402, motor turns/s for ODrive), and heartbeat silencing (a fault).
#include <cstdint>

#include "strider/core/time.hpp"

namespace strider::hal::sim {

class SimMotorController {
 public:
  virtual ~SimMotorController() = default;
  virtual void power_on(core::TimeNs now) = 0;
  // power_stage: the safe-torque-off input (the robot's motor-enable line).
  virtual void step(core::TimeNs now, double dt, bool power_stage) = 0;
  virtual void set_heartbeat_silenced(bool on) = 0;
  [[nodiscard]] virtual double velocity() const = 0;
  [[nodiscard]] virtual std::uint8_t node_id() const = 0;
};

}  // namespace strider::hal::sim
