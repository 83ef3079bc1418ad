#pragma once
// Odometry fusion for a skid-steer robot at the control rate: an EKF over (x, y, yaw, gyro
// bias). The wheels give the distance; the gyro (bias removed) gives the turn; the wheels' own
// turn is a measurement of the unbiased gyro rate, which is what makes the bias observable
// (standing still, driving straight). When the wheels and the gyro disagree by more than the
// gate, the wheels are slipping: the update is skipped and counted. Without a fresh gyro the
// wheels' turn drives the heading. Fixed size, no allocation; bad input is counted and skipped.
#include <cstdint>

#include "strider/core/geometry.hpp"

namespace strider::perception {

struct OdomFilterParams {
  double distance_noise = 0.02;      // m per m travelled (1 sigma)
  double gyro_noise = 0.003;         // rad/s / sqrt(Hz), the gyro's angle random walk
  double bias_walk = 2e-5;           // rad/s / sqrt(s), how fast the bias wanders
  double initial_bias_sigma = 0.02;  // rad/s
  double wheel_rate_noise = 0.02;    // rad/s: the wheels' turn rate when they do not slip
  double turn_slip = 0.15;           // the wheels' turn-rate error grows by this fraction of it
  double slip_gate = 4.0;            // innovations beyond this many sigma are slip
  double max_step = 0.5;             // s; the noise of a longer gap (a stall) is taken as this long
};

struct OdomFilterInput {
  double dt = 0.0;          // s since the last step
  double distance = 0.0;    // m the wheels travelled (forward positive)
  double wheel_turn = 0.0;  // rad the wheels turned (from the track difference)
  bool has_gyro = false;
  double gyro_turn = 0.0;  // rad the gyro measured over dt
};

struct OdomFilterCounters {
  std::uint64_t steps = 0, gyro_steps = 0, wheel_only_steps = 0, slips = 0, rejected_input = 0;
};

class OdomFilter {
 public:
  explicit OdomFilter(const OdomFilterParams& p = {}) : p_(p) { reset({}); }
  void reset(const core::Pose2& pose);
  // One control cycle; false (counted, state unchanged) for non-finite or impossible input.
  bool step(const OdomFilterInput& in);
  [[nodiscard]] const core::Pose2& pose() const { return pose_; }
  [[nodiscard]] double bias() const { return bias_; }
  [[nodiscard]] double yaw_sigma() const;
  [[nodiscard]] double bias_sigma() const;
  [[nodiscard]] bool slipping() const { return slipping_; }
  [[nodiscard]] const OdomFilterCounters& counters() const { return counters_; }

 private:
  OdomFilterParams p_;
  core::Pose2 pose_{};
  double bias_ = 0.0;
  double cov_[4][4] = {};
  bool slipping_ = false;
  OdomFilterCounters counters_{};
};

}  // namespace strider::perception
