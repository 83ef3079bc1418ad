#pragma once
// Inertial measurement unit (for example a flight controller over MAVLink).
#include <cstdint>
#include <span>

#include "strider/core/status.hpp"
#include "strider/core/time.hpp"

namespace strider::hal {

struct ImuSample {
  core::TimeNs stamp = 0;
  float accel[3] = {0, 0, 0};  // m/s^2, body frame
  float gyro[3] = {0, 0, 0};   // rad/s
  bool has_attitude = false;
  float attitude[4] = {1, 0, 0, 0};  // quaternion w, x, y, z (when has_attitude)
};

class Imu {
 public:
  virtual ~Imu() = default;
  // Copies up to out.size() pending samples, oldest first; `count` says how many.
  [[nodiscard]] virtual core::Status read(std::span<ImuSample> out, std::size_t& count) = 0;
};

}  // namespace strider::hal
