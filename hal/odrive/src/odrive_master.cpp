#include "strider/hal/odrive/odrive_master.hpp"

#include <cmath>

namespace strider::hal::odrive {

core::Status OdriveMaster::init(CanBus& bus, std::span<const AxisSpec> axes,
                                const OdriveConfig& config) {
  if (axes.empty() || axes.size() > kMaxAxes) {
    return {core::StatusCode::kInvalidArgument, "between 1 and 8 ODrive axes per master"};
  }
  bus_ = &bus;
  cfg_ = config;
  count_ = axes.size();
  for (std::size_t i = 0; i < count_; ++i) {
    axes_[i] = Axis{};
    axes_[i].spec = axes[i];
    if (axes[i].node_id > 63 || !(axes[i].turns_per_rad > 0.0)) {
      return {core::StatusCode::kInvalidArgument, "ODrive node id above 63 or gear ratio"};
    }
  }
  return core::Status::ok();
}

void OdriveMaster::send(const CanFrame& f) {
  if (!bus_->send(f).is_ok()) ++counters_.tx_failures;
}

void OdriveMaster::command(std::span<const double> wheel_velocity, DriveRequest request) {
  if (request == DriveRequest::kQuickStop && request_ != DriveRequest::kQuickStop) {
    ++counters_.quick_stops;
  }
  request_ = request;
  for (std::size_t i = 0; i < count_; ++i) {
    axes_[i].target =
        i < wheel_velocity.size() && request == DriveRequest::kEnable ? wheel_velocity[i] : 0.0;
  }
}

void OdriveMaster::emergency_stop() {
  for (std::size_t i = 0; i < count_; ++i) {
    if (bus_->send(set_input_vel(axes_[i].spec.node_id, 0.0F, 0.0F)).is_ok()) {
      counters_.estop_frames.fetch_add(1, std::memory_order_relaxed);
    }
  }
}

void OdriveMaster::release() {
  for (std::size_t i = 0; i < count_; ++i) {
    send(set_input_vel(axes_[i].spec.node_id, 0.0F, 0.0F));
    send(set_axis_state(axes_[i].spec.node_id, AxisState::kIdle));
  }
  request_ = DriveRequest::kDisable;
}

std::size_t OdriveMaster::receive_filters(std::span<CanFilter> out) const {
  std::size_t n = 0;
  for (std::size_t i = 0; i < count_ && n < out.size(); ++i) {
    out[n++] = CanFilter{static_cast<std::uint32_t>(axes_[i].spec.node_id) << 5, 0x7E0};
  }
  return n;
}

void OdriveMaster::enter(Axis& a, AxisPhase p, core::TimeNs now) {
  a.status.phase = p;
  a.phase_since = now;
  a.requested_at = -1;
  a.requested = AxisState::kUndefined;
}

void OdriveMaster::request_state(Axis& a, AxisState s, core::TimeNs now) {
  if (a.requested == s && a.requested_at >= 0 && now - a.requested_at < cfg_.transition_timeout) {
    return;  // asked already; give it time
  }
  if (a.requested == s && a.requested_at >= 0) ++counters_.transition_timeouts;
  send(set_axis_state(a.spec.node_id, s));
  a.requested = s;
  a.requested_at = now;
}

void OdriveMaster::handle(const CanFrame& f, core::TimeNs now) {
  ++counters_.frames_rx;
  if ((f.flags & (CanFrame::kError | CanFrame::kRemote | CanFrame::kExtended)) != 0) {
    ++counters_.ignored;
    return;
  }
  const auto node = static_cast<std::uint8_t>(f.id >> 5);
  const std::uint32_t cmd = f.id & 0x1F;
  Axis* a = nullptr;
  for (std::size_t i = 0; i < count_; ++i) {
    if (axes_[i].spec.node_id == node) a = &axes_[i];
  }
  if (a == nullptr || (cmd != kHeartbeat && cmd != kEncoderEstimates)) {
    // Our own commands echoed by another host, or a node we do not drive.
    if (a == nullptr || (cmd != kSetInputVel && cmd != kSetAxisState && cmd != kSetControllerMode &&
                         cmd != kClearErrors && cmd != kEstop)) {
      ++counters_.unexpected;
    }
    return;
  }
  if (f.dlc != 8) {
    ++counters_.malformed;
    return;
  }
  if (cmd == kHeartbeat) {
    const std::uint32_t error = get_u32le(f.data);
    const auto state = static_cast<AxisState>(f.data[4]);
    if (error != 0 && a->error == 0) ++counters_.axis_errors;
    const AxisState before = a->state;
    a->error = error;
    a->state = state;
    a->last_heartbeat = now;
    a->status.fault_code = error;
    AxisStatus& st = a->status;
    if (st.phase == AxisPhase::kWaitBoot || st.phase == AxisPhase::kLost) {
      // First sign of life (or back after silence): configure it again.
      send(clear_errors(node));
      send(set_controller_mode(node, kControlModeVelocity, kInputModeVelRamp));
      enter(*a, AxisPhase::kConfiguring, now);
      return;
    }
    if (st.phase == AxisPhase::kConfiguring) {
      if (error == 0) enter(*a, AxisPhase::kEnabling, now);
      return;
    }
    if ((st.phase == AxisPhase::kEnabling || st.phase == AxisPhase::kOperational) && error != 0) {
      enter(*a, AxisPhase::kFault, now);
    } else if (st.phase == AxisPhase::kOperational && request_ == DriveRequest::kEnable &&
               before == AxisState::kClosedLoopControl && state == AxisState::kIdle) {
      ++counters_.unexpected_idle;  // its watchdog, or a reboot: it stopped holding the wheel
      enter(*a, AxisPhase::kFault, now);
    }
    return;
  }
  // Encoder estimates: motor turns and turns/s.
  const float pos = get_f32(f.data);
  const float vel = get_f32(f.data + 4);
  if (!std::isfinite(pos) || !std::isfinite(vel)) {
    ++counters_.malformed;
    return;
  }
  const double k = a->spec.direction / a->spec.turns_per_rad;
  a->status.position = pos * k;
  a->status.velocity = vel * k;
  a->status.feedback_stamp = now;
  a->status.position_stamp = f.stamp > 0 ? f.stamp : now;
}

void OdriveMaster::advance(Axis& a, core::TimeNs now) {
  AxisStatus& st = a.status;
  if (st.phase != AxisPhase::kWaitBoot && st.phase != AxisPhase::kLost && a.last_heartbeat >= 0 &&
      now - a.last_heartbeat > cfg_.heartbeat_timeout) {
    ++counters_.heartbeat_losses;
    enter(a, AxisPhase::kLost, now);
    st.enabled = false;
    return;
  }
  switch (st.phase) {
    case AxisPhase::kWaitBoot:
    case AxisPhase::kLost:
    case AxisPhase::kFailed:
    case AxisPhase::kConfiguring:
      st.enabled = false;
      return;
    case AxisPhase::kFault:
      // Latched while a quick stop runs or motion is still asked for; cleared when the drive
      // layer has moved on to "disabled" (the robot at rest, waiting for its operator).
      if (request_ == DriveRequest::kDisable && now - a.phase_since > cfg_.retry_pause / 2) {
        if (a.error == 0 && a.state == AxisState::kIdle) {
          enter(a, AxisPhase::kEnabling, now);
        } else {
          send(clear_errors(a.spec.node_id));
          ++counters_.clear_errors;
          a.phase_since = now;
        }
      }
      break;
    case AxisPhase::kEnabling:
    case AxisPhase::kOperational: {
      const bool want_loop = request_ == DriveRequest::kEnable;
      const bool stopping = request_ == DriveRequest::kQuickStop;
      // A quick stop keeps the loop closed (it brakes to the zero set point) if it was.
      const AxisState want = want_loop || (stopping && a.state == AxisState::kClosedLoopControl)
                                 ? AxisState::kClosedLoopControl
                                 : AxisState::kIdle;
      if (a.state != want) {
        request_state(a, want, now);
        st.phase = AxisPhase::kEnabling;
      } else {
        a.requested_at = -1;
        st.phase = AxisPhase::kOperational;
      }
      break;
    }
  }
  st.enabled = st.phase == AxisPhase::kOperational && a.state == AxisState::kClosedLoopControl;
  // The set point every cycle: it is also what keeps the axis' watchdog fed.
  const double turns = st.enabled && request_ == DriveRequest::kEnable
                           ? a.target * a.spec.turns_per_rad * a.spec.direction
                           : 0.0;
  send(set_input_vel(a.spec.node_id, static_cast<float>(turns), 0.0F));
}

void OdriveMaster::update(core::TimeNs now) {
  CanFrame f;
  while (bus_->receive(f).is_ok()) handle(f, now);
  for (std::size_t i = 0; i < count_; ++i) advance(axes_[i], now);
}

bool OdriveMaster::all_ready(core::TimeNs now, bool enabled) const {
  for (std::size_t i = 0; i < count_; ++i) {
    const AxisStatus& s = axes_[i].status;
    if (s.phase != AxisPhase::kOperational || s.feedback_stamp < 0 ||
        now - s.feedback_stamp > cfg_.feedback_timeout || (enabled && !s.enabled)) {
      return false;
    }
  }
  return true;
}

}  // namespace strider::hal::odrive
