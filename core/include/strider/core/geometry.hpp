#pragma once
// Minimal fixed-size geometry shared by every layer (HAL simulation, perception, navigation).
// Modules above the HAL may use Eigen for heavier algebra; these types keep core dependency-free.
#include <cmath>
#include <cstddef>

namespace strider::core {

struct Vec3 {
  double x = 0.0, y = 0.0, z = 0.0;
  constexpr Vec3 operator+(const Vec3& o) const { return {x + o.x, y + o.y, z + o.z}; }
  constexpr Vec3 operator-(const Vec3& o) const { return {x - o.x, y - o.y, z - o.z}; }
  constexpr Vec3 operator*(double s) const { return {x * s, y * s, z * s}; }
  [[nodiscard]] constexpr double dot(const Vec3& o) const { return x * o.x + y * o.y + z * o.z; }
  [[nodiscard]] double norm() const { return std::sqrt(dot(*this)); }
};

// Rigid transform: p_parent = R * p_child + t. R is row-major.
struct Pose3 {
  double r[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  Vec3 t{};

  // Roll about x, then pitch about y, then yaw about z (R = Rz(yaw) Ry(pitch) Rx(roll)).
  static Pose3 from_xyz_rpy(double x, double y, double z, double roll, double pitch, double yaw) {
    const double cr = std::cos(roll), sr = std::sin(roll);
    const double cp = std::cos(pitch), sp = std::sin(pitch);
    const double cy = std::cos(yaw), sy = std::sin(yaw);
    Pose3 p;
    p.r[0] = cy * cp;
    p.r[1] = cy * sp * sr - sy * cr;
    p.r[2] = cy * sp * cr + sy * sr;
    p.r[3] = sy * cp;
    p.r[4] = sy * sp * sr + cy * cr;
    p.r[5] = sy * sp * cr - cy * sr;
    p.r[6] = -sp;
    p.r[7] = cp * sr;
    p.r[8] = cp * cr;
    p.t = {x, y, z};
    return p;
  }

  [[nodiscard]] Vec3 rotate(const Vec3& v) const {
    return {r[0] * v.x + r[1] * v.y + r[2] * v.z, r[3] * v.x + r[4] * v.y + r[5] * v.z,
            r[6] * v.x + r[7] * v.y + r[8] * v.z};
  }
  [[nodiscard]] Vec3 apply(const Vec3& v) const { return rotate(v) + t; }

  // this * other: first other, then this.
  [[nodiscard]] Pose3 compose(const Pose3& o) const {
    Pose3 p;
    for (std::size_t i = 0; i < 3; ++i) {
      for (std::size_t j = 0; j < 3; ++j) {
        p.r[i * 3 + j] = r[i * 3] * o.r[j] + r[i * 3 + 1] * o.r[3 + j] + r[i * 3 + 2] * o.r[6 + j];
      }
    }
    p.t = apply(o.t);
    return p;
  }
};

// An angle wrapped into [-pi, pi]; NaN for a non-finite one. A loop of 2 pi steps would never
// finish on a huge finite angle (1e300 - 2 pi == 1e300: a fuzzed odometry heading did that);
// the remainder is exact, and equals the one step the usual case needs.
inline double wrap_angle(double a) {
  constexpr double kPi = 3.14159265358979323846;
  if (a >= -kPi && a <= kPi) return a;
  return std::remainder(a, 2.0 * kPi);
}

// Planar robot pose in the world frame.
struct Pose2 {
  double x = 0.0, y = 0.0, yaw = 0.0;
  [[nodiscard]] Pose3 to_pose3() const { return Pose3::from_xyz_rpy(x, y, 0.0, 0.0, 0.0, yaw); }
};

}  // namespace strider::core
