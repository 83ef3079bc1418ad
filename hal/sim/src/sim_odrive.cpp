#include "strider/hal/sim/sim_odrive.hpp"

#include <algorithm>
#include <cmath>

namespace strider::hal::sim {

namespace od = odrive;

void SimOdriveAxis::attach(const SimOdriveConfig& cfg, CanBus* bus) {
  cfg_ = cfg;
  bus_ = bus;
}

void SimOdriveAxis::send(const CanFrame& f) {
  if (bus_ != nullptr) (void)bus_->send(f);
}

void SimOdriveAxis::power_on(core::TimeNs now) {
  state_ = od::AxisState::kIdle;
  error_ = 0;
  velocity_mode_ = false;
  input_ = ramped_ = 0.0;
  next_heartbeat_ = now;
  next_estimate_ = now;
  last_set_point_ = now;
}

void SimOdriveAxis::handle(const CanFrame& f, core::TimeNs now) {
  ++counters_.frames_rx;
  if ((f.flags & (CanFrame::kRemote | CanFrame::kExtended | CanFrame::kError)) != 0) return;
  if ((f.id >> 5) != cfg_.node_id) return;
  switch (f.id & 0x1F) {
    case od::kSetAxisState: {
      if (f.dlc < 4) return;
      ++counters_.state_requests;
      const auto s = static_cast<od::AxisState>(od::get_u32le(f.data));
      if (s == od::AxisState::kIdle) state_ = s;
      // Closed loop needs a clean axis and velocity control configured.
      if (s == od::AxisState::kClosedLoopControl && error_ == 0 && velocity_mode_) {
        state_ = s;
        last_set_point_ = now;
      }
      break;
    }
    case od::kSetControllerMode:
      if (f.dlc < 8) return;
      velocity_mode_ = static_cast<std::int32_t>(od::get_u32le(f.data)) == od::kControlModeVelocity;
      break;
    case od::kSetInputVel: {
      if (f.dlc < 8) return;
      const float v = od::get_f32(f.data);
      if (!std::isfinite(v)) return;
      ++counters_.set_points;
      input_ = std::clamp(static_cast<double>(v), -cfg_.vel_limit, cfg_.vel_limit);
      last_set_point_ = now;
      break;
    }
    case od::kClearErrors:
      error_ = 0;
      break;
    case od::kEstop:
      error_ |= od::kErrorEstopRequested;
      state_ = od::AxisState::kIdle;
      break;
    default:
      break;
  }
}

void SimOdriveAxis::step(core::TimeNs now, double dt, bool power_stage) {
  CanFrame f;
  while (bus_ != nullptr && bus_->receive(f).is_ok()) handle(f, now);
  const bool loop = state_ == od::AxisState::kClosedLoopControl;
  if (loop && now - last_set_point_ > cfg_.watchdog) {
    ++counters_.watchdog_trips;
    error_ |= od::kErrorWatchdogTimerExpired;
    state_ = od::AxisState::kIdle;
  }
  if (state_ == od::AxisState::kClosedLoopControl && power_stage) {
    const double a = (input_ == 0.0 ? cfg_.brake_accel : cfg_.vel_ramp) * dt;
    ramped_ += std::clamp(input_ - ramped_, -a, a);
    velocity_ += (ramped_ - velocity_) * std::min(1.0, dt / cfg_.time_constant);
  } else {
    ramped_ = velocity_;
    velocity_ -= velocity_ * std::min(1.0, dt / cfg_.coast_time_constant);
  }
  if (std::fabs(velocity_) < 1e-3 && input_ == 0.0) velocity_ = 0.0;
  position_ += velocity_ * dt;
  if (silenced_) return;
  if (now >= next_heartbeat_) {
    next_heartbeat_ = now + core::from_ms(100);
    CanFrame h;
    h.id = od::frame_id(cfg_.node_id, od::kHeartbeat);
    h.dlc = 8;
    od::put_u32le(h.data, error_);
    h.data[4] = static_cast<std::uint8_t>(state_);
    send(h);
  }
  if (now >= next_estimate_) {
    next_estimate_ = now + core::from_ms(10);
    CanFrame e;
    e.id = od::frame_id(cfg_.node_id, od::kEncoderEstimates);
    e.dlc = 8;
    od::put_f32(e.data, static_cast<float>(position_));
    od::put_f32(e.data + 4, static_cast<float>(velocity_));
    send(e);
  }
}

}  // namespace strider::hal::sim
