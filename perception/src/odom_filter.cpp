#include "strider/perception/odom_filter.hpp"

#include <algorithm>
#include <cmath>

namespace strider::perception {

void OdomFilter::reset(const core::Pose2& pose) {
  pose_ = pose;
  bias_ = 0.0;
  for (auto& row : cov_) {
    for (double& v : row) v = 0.0;
  }
  cov_[3][3] = p_.initial_bias_sigma * p_.initial_bias_sigma;
  slipping_ = false;
}

double OdomFilter::yaw_sigma() const {
  return std::sqrt(cov_[2][2]);
}
double OdomFilter::bias_sigma() const {
  return std::sqrt(cov_[3][3]);
}

bool OdomFilter::step(const OdomFilterInput& in) {
  const bool finite = std::isfinite(in.dt) && std::isfinite(in.distance) &&
                      std::isfinite(in.wheel_turn) && (!in.has_gyro || std::isfinite(in.gyro_turn));
  // Faster than 10 m/s or 20 rad/s is an encoder or gyro glitch, not motion.
  const double span = std::max(in.dt, 0.0);
  if (!finite || std::fabs(in.distance) > 10.0 * span + 0.1 ||
      std::fabs(in.wheel_turn) > 20.0 * span + 0.1 ||
      (in.has_gyro && std::fabs(in.gyro_turn) > 20.0 * span + 0.1)) {
    ++counters_.rejected_input;
    return false;
  }
  ++counters_.steps;
  // A stalled cycle still moves the robot by what the wheels rolled; only the noise model
  // takes the step as at most max_step long.
  const double dt = std::clamp(span, 1e-4, p_.max_step);
  // Predict: the turn from the gyro less its bias, or the wheels' turn.
  double turn = in.wheel_turn;
  double turn_var = 0.0;
  double dturn_dbias = 0.0;
  if (in.has_gyro) {
    turn = in.gyro_turn - bias_ * dt;
    turn_var = p_.gyro_noise * p_.gyro_noise * dt;
    dturn_dbias = -dt;
    ++counters_.gyro_steps;
  } else {
    const double s = p_.wheel_rate_noise * dt + p_.turn_slip * std::fabs(in.wheel_turn);
    turn_var = s * s;
    ++counters_.wheel_only_steps;
  }
  const double mid = pose_.yaw + 0.5 * turn;
  const double c = std::cos(mid), s = std::sin(mid);
  const double d = in.distance;
  pose_.x += d * c;
  pose_.y += d * s;
  pose_.yaw = core::wrap_angle(pose_.yaw + turn);
  // F = d(new state)/d(old state); the turn depends on the bias.
  double f[4][4] = {{1, 0, -d * s, -d * s * 0.5 * dturn_dbias},
                    {0, 1, d * c, d * c * 0.5 * dturn_dbias},
                    {0, 0, 1, dturn_dbias},
                    {0, 0, 0, 1}};
  double fp[4][4] = {};
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      for (int k = 0; k < 4; ++k) fp[i][j] += f[i][k] * cov_[k][j];
    }
  }
  double next[4][4] = {};
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      for (int k = 0; k < 4; ++k) next[i][j] += fp[i][k] * f[j][k];
    }
  }
  // Process noise: distance along the heading, the turn's noise through the mid heading.
  const double qd = p_.distance_noise * p_.distance_noise * std::fabs(d) + 1e-12;
  next[0][0] += qd * c * c + 0.25 * d * d * s * s * turn_var;
  next[1][1] += qd * s * s + 0.25 * d * d * c * c * turn_var;
  next[0][1] += qd * c * s - 0.25 * d * d * s * c * turn_var;
  next[1][0] = next[0][1];
  next[2][2] += turn_var;
  next[3][3] += p_.bias_walk * p_.bias_walk * dt;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) cov_[i][j] = next[i][j];
  }
  slipping_ = false;
  if (!in.has_gyro) return true;
  // Update: the wheels' turn measures the unbiased gyro turn, h = gyro_turn - bias * dt. Its
  // noise grows with the turn: skid-steer wheels scrub in every turn.
  const double r_sigma = p_.wheel_rate_noise * dt + p_.turn_slip * std::fabs(in.wheel_turn);
  const double innovation = in.wheel_turn - (in.gyro_turn - bias_ * dt);
  // H = [0 0 0 -dt] on the bias (the heading's predicted turn already used the gyro).
  const double h3 = -dt;
  const double sv = h3 * h3 * cov_[3][3] + r_sigma * r_sigma;
  if (innovation * innovation > p_.slip_gate * p_.slip_gate * sv) {
    slipping_ = true;
    ++counters_.slips;
    return true;
  }
  double k[4];
  for (int i = 0; i < 4; ++i) k[i] = cov_[i][3] * h3 / sv;
  bias_ += k[3] * innovation;
  // The heading is not measured by this update; its correlation with the bias is kept.
  pose_.x += k[0] * innovation;
  pose_.y += k[1] * innovation;
  pose_.yaw = core::wrap_angle(pose_.yaw + k[2] * innovation);
  double row3[4];
  for (int j = 0; j < 4; ++j) row3[j] = h3 * cov_[3][j];
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) cov_[i][j] -= k[i] * row3[j];
  }
  return true;
}

}  // namespace strider::perception
