#pragma once
// ODrive CANSimple, firmware 0.5: 11-bit id = node << 5 | command, little-endian payloads,
// floats as IEEE 754 single. The identifiers and states Strider's master and the simulated
// axis both speak. (Firmware 0.6 moved several ids and changed the heartbeat: not this one.)
#include <cstdint>
#include <cstring>

#include "strider/hal/can_bus.hpp"

namespace strider::hal::odrive {

inline constexpr std::uint32_t kHeartbeat = 0x001;          // u32 axis error, u8 state, flags
inline constexpr std::uint32_t kEstop = 0x002;              // axis to IDLE with ESTOP error
inline constexpr std::uint32_t kSetAxisState = 0x007;       // u32 requested state
inline constexpr std::uint32_t kEncoderEstimates = 0x009;   // f32 pos (turns), f32 vel (turns/s)
inline constexpr std::uint32_t kSetControllerMode = 0x00B;  // i32 control mode, i32 input mode
inline constexpr std::uint32_t kSetInputVel = 0x00D;        // f32 vel (turns/s), f32 torque ff
inline constexpr std::uint32_t kClearErrors = 0x018;

enum class AxisState : std::uint8_t {
  kUndefined = 0,
  kIdle = 1,
  kStartupSequence = 2,
  kFullCalibration = 3,
  kMotorCalibration = 4,
  kEncoderIndexSearch = 6,
  kEncoderOffsetCalibration = 7,
  kClosedLoopControl = 8,
};
inline constexpr std::int32_t kControlModeVelocity = 2;
inline constexpr std::int32_t kInputModeVelRamp = 2;

// Axis error bits (fw 0.5) Strider names in its report.
inline constexpr std::uint32_t kErrorWatchdogTimerExpired = 0x00000800;
inline constexpr std::uint32_t kErrorEstopRequested = 0x00004000;

constexpr std::uint32_t frame_id(std::uint8_t node, std::uint32_t cmd) {
  return static_cast<std::uint32_t>(node & 0x3F) << 5 | (cmd & 0x1F);
}
inline void put_f32(std::uint8_t* p, float v) {
  std::memcpy(p, &v, 4);
}  // little-endian host
inline float get_f32(const std::uint8_t* p) {
  float v = 0.0F;
  std::memcpy(&v, p, 4);
  return v;
}
inline void put_u32le(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
inline std::uint32_t get_u32le(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
         static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}

[[nodiscard]] CanFrame set_axis_state(std::uint8_t node, AxisState s);
[[nodiscard]] CanFrame set_input_vel(std::uint8_t node, float turns_per_s, float torque_ff);
[[nodiscard]] CanFrame set_controller_mode(std::uint8_t node, std::int32_t control,
                                           std::int32_t input);
[[nodiscard]] CanFrame clear_errors(std::uint8_t node);

}  // namespace strider::hal::odrive
