#include "strider/hal/odrive/cansimple.hpp"

namespace strider::hal::odrive {

CanFrame set_axis_state(std::uint8_t node, AxisState s) {
  CanFrame f;
  f.id = frame_id(node, kSetAxisState);
  f.dlc = 4;
  put_u32le(f.data, static_cast<std::uint32_t>(s));
  return f;
}

CanFrame set_input_vel(std::uint8_t node, float turns_per_s, float torque_ff) {
  CanFrame f;
  f.id = frame_id(node, kSetInputVel);
  f.dlc = 8;
  put_f32(f.data, turns_per_s);
  put_f32(f.data + 4, torque_ff);
  return f;
}

CanFrame set_controller_mode(std::uint8_t node, std::int32_t control, std::int32_t input) {
  CanFrame f;
  f.id = frame_id(node, kSetControllerMode);
  f.dlc = 8;
  put_u32le(f.data, static_cast<std::uint32_t>(control));
  put_u32le(f.data + 4, static_cast<std::uint32_t>(input));
  return f;
}

CanFrame clear_errors(std::uint8_t node) {
  CanFrame f;
  f.id = frame_id(node, kClearErrors);
  f.dlc = 0;
  return f;
}

}  // namespace strider::hal::odrive
