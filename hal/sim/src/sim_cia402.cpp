#include "strider/hal/sim/sim_cia402.hpp"

#include <algorithm>
#include <cmath>

namespace strider::hal::sim {

namespace co = canopen;
using co::PowerState;

namespace {

// Objects a PDO may carry, with their size in bits.
int mappable_bits(std::uint16_t index, bool rx) {
  if (rx) {
    if (index == co::kControlword) return 16;
    if (index == co::kTargetVelocity) return 32;
    if (index == co::kModesOfOperation) return 8;
    return 0;
  }
  if (index == co::kStatusword) return 16;
  if (index == co::kVelocityActual || index == co::kPositionActual) return 32;
  if (index == co::kModesDisplay) return 8;
  return 0;
}

}  // namespace

void SimCia402Drive::attach(const SimDriveConfig& cfg, CanBus* bus) {
  cfg_ = cfg;
  bus_ = bus;
}

void SimCia402Drive::send(const CanFrame& f) {
  if (bus_ != nullptr) (void)bus_->send(f);  // a drive cannot do more about a dead bus
}

void SimCia402Drive::reset_communication() {
  const std::uint8_t id = cfg_.node_id;
  heartbeat_ms_ = 0;
  consumer_ = 0;
  host_seen_ = -1;
  rpdo_ = Pdo{};
  rpdo_.cob_id = co::kRpdo1 + id;
  rpdo_.count = 2;
  rpdo_.map[0] = co::map_entry(co::kControlword, 0, 16);
  rpdo_.map[1] = co::map_entry(co::kTargetVelocity, 0, 32);
  tpdo_[0] = Pdo{};
  tpdo_[0].cob_id = co::kTpdo1 + id;
  tpdo_[0].count = 2;
  tpdo_[0].map[0] = co::map_entry(co::kStatusword, 0, 16);
  tpdo_[0].map[1] = co::map_entry(co::kVelocityActual, 0, 32);
  tpdo_[1] = Pdo{};
  tpdo_[1].cob_id = co::kPdoDisabled | (co::kTpdo2 + id);
  tpdo_[1].count = 1;
  tpdo_[1].map[0] = co::map_entry(co::kPositionActual, 0, 32);
}

void SimCia402Drive::power_on(core::TimeNs now) {
  reset_communication();
  state_ = PowerState::kSwitchOnDisabled;
  controlword_ = 0;
  error_code_ = 0;
  error_register_ = 0;
  mode_ = 0;
  target_ = 0;
  profile_ = 0.0;
  sto_reported_ = false;
  nmt_ = co::NmtState::kPreOperational;
  next_heartbeat_ = now;
  ++counters_.boots;
  send(co::heartbeat_frame(cfg_.node_id, co::NmtState::kBootUp));
}

std::uint16_t SimCia402Drive::statusword() const {
  std::uint16_t sw = co::encode_state(state_, voltage_);
  if (state_ != PowerState::kQuickStopActive) sw |= 0x20;  // bit 5: quick stop not active
  sw |= 0x200;                                             // bit 9: remote (bus controlled)
  if (std::fabs(velocity_ - target_) <
      0.02 * std::max(1.0, std::fabs(static_cast<double>(target_)))) {
    sw |= 0x400;  // bit 10: target reached
  }
  return sw;
}

void SimCia402Drive::emcy(std::uint16_t code, core::TimeNs /*now*/) {
  error_code_ = code;
  CanFrame f;
  f.id = co::kEmcy + cfg_.node_id;
  f.dlc = 8;
  co::put_u16(f.data, code);
  f.data[2] = error_register_;
  send(f);
  ++counters_.emcys;
}

void SimCia402Drive::fault(std::uint16_t code, core::TimeNs now) {
  error_register_ |= 0x01;
  if (code == co::kEmcyHeartbeat) error_register_ |= 0x10;  // communication error
  emcy(code, now);
  if (state_ != PowerState::kFault) state_ = PowerState::kFaultReactionActive;
}

void SimCia402Drive::apply_controlword(std::uint16_t cw) {
  const std::uint16_t prev = controlword_;
  controlword_ = cw;
  const bool reset_edge = (cw & 0x80) != 0 && (prev & 0x80) == 0;
  switch (state_) {
    case PowerState::kFault:
      if (reset_edge) {
        state_ = PowerState::kSwitchOnDisabled;
        error_register_ = 0;
        error_code_ = 0;
      }
      return;
    case PowerState::kFaultReactionActive:
    case PowerState::kNotReadyToSwitchOn:
      return;
    default:
      break;
  }
  if ((cw & 0x02) == 0) {  // disable voltage
    state_ = PowerState::kSwitchOnDisabled;
    return;
  }
  if ((cw & 0x06) == 0x02) {  // quick stop; repeated while active, it keeps the ramp going
    if (state_ == PowerState::kOperationEnabled) {
      state_ = PowerState::kQuickStopActive;
    } else if (state_ != PowerState::kQuickStopActive) {
      state_ = PowerState::kSwitchOnDisabled;
    }
    return;
  }
  if (state_ == PowerState::kQuickStopActive) return;  // leaves by itself when stopped
  const std::uint16_t cmd = cw & 0x0F;
  if (cmd == 0x06 || cmd == 0x0E) {  // shutdown
    if (state_ != PowerState::kSwitchOnDisabled || voltage_) state_ = PowerState::kReadyToSwitchOn;
  } else if (cmd == 0x07) {  // switch on / disable operation
    if (state_ == PowerState::kReadyToSwitchOn || state_ == PowerState::kOperationEnabled) {
      state_ = PowerState::kSwitchedOn;
    }
  } else if (cmd == 0x0F) {  // enable operation (from ready: switch on and enable at once)
    if (state_ == PowerState::kSwitchedOn || state_ == PowerState::kReadyToSwitchOn) {
      state_ = PowerState::kOperationEnabled;
    }
  }
}

bool SimCia402Drive::od_read(std::uint16_t index, std::uint8_t sub, std::uint32_t& v,
                             std::uint8_t& size, std::uint32_t& abort) const {
  auto one = [&](std::uint32_t value, std::uint8_t bytes) {
    if (sub != 0) {
      abort = co::kAbortNoSubindex;
      return false;
    }
    v = value;
    size = bytes;
    return true;
  };
  switch (index) {
    case co::kDeviceType:
      return one(0x00020192, 4);  // CiA 402 servo drive
    case co::kErrorRegister:
      return one(error_register_, 1);
    case co::kProducerHeartbeat:
      return one(heartbeat_ms_, 2);
    case co::kErrorCode:
      return one(error_code_, 2);
    case co::kControlword:
      return one(controlword_, 2);
    case co::kStatusword:
      return one(statusword(), 2);
    case co::kModesOfOperation:
    case co::kModesDisplay:
      return one(static_cast<std::uint8_t>(mode_), 1);
    case co::kPositionActual:
      return one(static_cast<std::uint32_t>(position()), 4);
    case co::kVelocityActual:
      return one(static_cast<std::uint32_t>(static_cast<std::int32_t>(std::lround(velocity_))), 4);
    case co::kProfileAcceleration:
      return one(accel_, 4);
    case co::kProfileDeceleration:
      return one(decel_, 4);
    case co::kQuickStopDeceleration:
      return one(quick_decel_, 4);
    case co::kTargetVelocity:
      return one(static_cast<std::uint32_t>(target_), 4);
    case co::kConsumerHeartbeat:
      if (sub == 0) return v = 1, size = 1, true;
      if (sub == 1) return v = consumer_, size = 4, true;
      abort = co::kAbortNoSubindex;
      return false;
    default:
      break;
  }
  const Pdo* p = nullptr;
  bool map = false;
  if (index == co::kRpdoComm || index == co::kRpdoMap) p = &rpdo_, map = index == co::kRpdoMap;
  if (index == co::kTpdoComm || index == co::kTpdoMap) p = &tpdo_[0], map = index == co::kTpdoMap;
  if (index == co::kTpdoComm + 1 || index == co::kTpdoMap + 1) {
    p = &tpdo_[1];
    map = index == co::kTpdoMap + 1;
  }
  if (p == nullptr) {
    abort = co::kAbortNoObject;
    return false;
  }
  if (map) {
    if (sub == 0) return v = p->count, size = 1, true;
    if (sub <= 4) return v = p->map[sub - 1], size = 4, true;
  } else {
    if (sub == 1) return v = p->cob_id, size = 4, true;
    if (sub == 2) return v = p->type, size = 1, true;
    if (sub == 5) return v = p->event_ms, size = 2, true;
  }
  abort = co::kAbortNoSubindex;
  return false;
}

bool SimCia402Drive::pdo_write(Pdo& p, bool rx, std::uint8_t sub, std::uint32_t v,
                               std::uint32_t& abort) {
  if (sub == 0) {  // mapping count: validates the entries
    if (v > 4) return abort = co::kAbortRange, false;
    int bits = 0;
    for (std::uint32_t i = 0; i < v; ++i) {
      const std::uint32_t e = p.map[i];
      const int b = mappable_bits(static_cast<std::uint16_t>(e >> 16), rx);
      if (b == 0 || b != static_cast<int>(e & 0xFF)) return abort = co::kAbortNotMappable, false;
      bits += b;
    }
    if (bits > 64) return abort = co::kAbortLength, false;
    p.count = static_cast<std::uint8_t>(v);
    return true;
  }
  if (sub > 4) return abort = co::kAbortNoSubindex, false;
  // Entries change only while the mapping is switched off (count 0) and the PDO disabled.
  if (p.count != 0 || (p.cob_id & co::kPdoDisabled) == 0) {
    return abort = co::kAbortDeviceState, false;
  }
  p.map[sub - 1] = v;
  return true;
}

bool SimCia402Drive::od_write(std::uint16_t index, std::uint8_t sub, std::uint32_t v,
                              std::uint8_t size, std::uint32_t& abort) {
  std::uint32_t cur = 0;
  std::uint8_t cur_size = 0;
  if (!od_read(index, sub, cur, cur_size, abort)) return false;
  if (size != 0 && size != cur_size) return abort = co::kAbortLength, false;
  switch (index) {
    case co::kDeviceType:
    case co::kErrorRegister:
    case co::kErrorCode:
    case co::kStatusword:
    case co::kModesDisplay:
    case co::kPositionActual:
    case co::kVelocityActual:
      return abort = co::kAbortReadOnly, false;
    case co::kProducerHeartbeat:
      heartbeat_ms_ = static_cast<std::uint16_t>(v);
      return true;
    case co::kConsumerHeartbeat:
      if (sub == 0) return abort = co::kAbortReadOnly, false;
      consumer_ = v;
      host_seen_ = -1;
      return true;
    case co::kControlword:
      apply_controlword(static_cast<std::uint16_t>(v));
      return true;
    case co::kModesOfOperation: {
      const auto m = static_cast<std::int8_t>(v);
      if (m != co::kModeProfileVelocity && m != co::kModeCyclicVelocity) {
        return abort = co::kAbortRange, false;
      }
      mode_ = m;
      return true;
    }
    case co::kProfileAcceleration:
    case co::kProfileDeceleration:
      if (v == 0) return abort = co::kAbortRange, false;
      (index == co::kProfileAcceleration ? accel_ : decel_) = v;
      return true;
    case co::kQuickStopDeceleration:
      if (v == 0) return abort = co::kAbortRange, false;
      quick_decel_ = v;
      return true;
    case co::kTargetVelocity:
      target_ = static_cast<std::int32_t>(v);
      return true;
    default:
      break;
  }
  const bool rx = index == co::kRpdoComm || index == co::kRpdoMap;
  Pdo& p = rx ? rpdo_ : tpdo_[(index & 0xFF) == 0 ? 0 : 1];
  if ((index & 0xFE00) == 0x1600 || (index & 0xFE00) == 0x1A00)
    return pdo_write(p, rx, sub, v, abort);
  if (sub == 1) {
    // The COB-ID may change only while the PDO is disabled (bit 31 set before and kept in
    // the write, or being set by it).
    if ((p.cob_id & co::kPdoDisabled) == 0 && (v & co::kPdoDisabled) == 0 && v != p.cob_id) {
      return abort = co::kAbortDeviceState, false;
    }
    p.cob_id = v;
    return true;
  }
  if (sub == 2) {
    if (v == 0 || (v > 240 && v < 254)) return abort = co::kAbortRange, false;
    p.type = static_cast<std::uint8_t>(v);
    return true;
  }
  p.event_ms = static_cast<std::uint16_t>(v);
  return true;
}

void SimCia402Drive::handle_sdo(const CanFrame& f) {
  ++counters_.sdo_requests;
  const std::uint8_t cmd = f.data[0];
  const std::uint16_t index = co::get_u16(f.data + 1);
  const std::uint8_t sub = f.data[3];
  CanFrame r;
  r.id = co::kSdoResponse + cfg_.node_id;
  r.dlc = 8;
  co::put_u16(r.data + 1, index);
  r.data[3] = sub;
  std::uint32_t abort = 0;
  // Command specifier; a request of the wrong length counts as an invalid command.
  const std::uint8_t ccs = f.dlc == 8 ? static_cast<std::uint8_t>(cmd >> 5) : 0xFF;
  if (ccs == 1) {  // download
    const bool expedited = (cmd & 0x02) != 0;
    const bool sized = (cmd & 0x01) != 0;
    if (!expedited) {
      abort = co::kAbortCommand;  // segmented transfers are not supported by this drive
    } else {
      const std::uint8_t size = sized ? static_cast<std::uint8_t>(4 - ((cmd >> 2) & 3)) : 0;
      std::uint32_t v = co::get_u32(f.data + 4);
      if (size > 0 && size < 4) v &= (1U << (8 * size)) - 1;
      if (od_write(index, sub, v, size, abort)) r.data[0] = co::kSdoDownloadResponse;
    }
  } else if (ccs == 2) {  // upload
    std::uint32_t v = 0;
    std::uint8_t size = 0;
    if (od_read(index, sub, v, size, abort)) {
      r.data[0] = static_cast<std::uint8_t>(co::kSdoUploadResponse | (4 - size) << 2);
      co::put_u32(r.data + 4, v);
    }
  } else {
    abort = co::kAbortCommand;
  }
  if (abort != 0) {
    r.data[0] = co::kSdoAbort;
    co::put_u32(r.data + 4, abort);
    ++counters_.sdo_aborts;
  }
  send(r);
}

void SimCia402Drive::send_tpdo(const Pdo& p) {
  CanFrame f;
  f.id = p.cob_id & 0x7FF;
  std::uint8_t n = 0;
  for (std::uint8_t i = 0; i < p.count; ++i) {
    const std::uint32_t e = p.map[i];
    std::uint32_t v = 0, abort = 0;
    std::uint8_t size = 0;
    if (!od_read(static_cast<std::uint16_t>(e >> 16), static_cast<std::uint8_t>(e >> 8), v, size,
                 abort)) {
      continue;
    }
    for (std::uint8_t b = 0; b < (e & 0xFF) / 8 && n < 8; ++b) {
      f.data[n++] = static_cast<std::uint8_t>(v >> (8 * b));
    }
  }
  f.dlc = n;
  send(f);
  ++counters_.tpdos;
}

void SimCia402Drive::handle(const CanFrame& f, core::TimeNs now) {
  ++counters_.frames_rx;
  const std::uint8_t id = cfg_.node_id;
  if ((f.flags & (CanFrame::kError | CanFrame::kRemote | CanFrame::kExtended)) != 0) return;
  if (f.id == co::kNmt) {
    if (f.dlc != 2 || (f.data[1] != 0 && f.data[1] != id)) return;
    // Leaving operational aborts the connection: an enabled drive quick-stops (the
    // abort-connection option code 0x6007 = 3 of CiA 402).
    const auto leave_operational = [this] {
      if (state_ == PowerState::kOperationEnabled) state_ = PowerState::kQuickStopActive;
    };
    switch (static_cast<co::NmtCommand>(f.data[0])) {
      case co::NmtCommand::kStart:
        nmt_ = co::NmtState::kOperational;
        break;
      case co::NmtCommand::kStop:
        leave_operational();
        nmt_ = co::NmtState::kStopped;
        break;
      case co::NmtCommand::kPreOperational:
        leave_operational();
        nmt_ = co::NmtState::kPreOperational;
        break;
      case co::NmtCommand::kResetNode:
        power_on(now);
        break;
      case co::NmtCommand::kResetCommunication:
        reset_communication();
        nmt_ = co::NmtState::kPreOperational;
        next_heartbeat_ = now;
        ++counters_.boots;
        send(co::heartbeat_frame(id, co::NmtState::kBootUp));
        break;
    }
    return;
  }
  if (f.id == co::kSdoRequest + id) {
    if (nmt_ != co::NmtState::kStopped) handle_sdo(f);
    return;
  }
  if (f.id == co::kSync) {
    if (nmt_ != co::NmtState::kOperational) return;
    for (Pdo& p : tpdo_) {
      if ((p.cob_id & co::kPdoDisabled) != 0 || p.type == 0 || p.type > 240) continue;
      if (++p.sync_seen >= p.type) {
        p.sync_seen = 0;
        send_tpdo(p);
      }
    }
    return;
  }
  const std::uint32_t host = consumer_ >> 16 & 0x7F;
  if (host != 0 && f.id == co::kHeartbeat + host && f.dlc >= 1) {
    host_seen_ = now;
    return;
  }
  if ((rpdo_.cob_id & co::kPdoDisabled) == 0 && f.id == (rpdo_.cob_id & 0x7FF)) {
    if (nmt_ != co::NmtState::kOperational) return;
    std::uint8_t need = 0;
    for (std::uint8_t i = 0; i < rpdo_.count; ++i)
      need = static_cast<std::uint8_t>(need + (rpdo_.map[i] & 0xFF) / 8);
    if (f.dlc < need) return;  // too short for its mapping: ignored, as CiA 301 asks
    ++counters_.rpdos;
    std::uint8_t n = 0;
    for (std::uint8_t i = 0; i < rpdo_.count; ++i) {
      const std::uint32_t e = rpdo_.map[i];
      const std::uint8_t bytes = static_cast<std::uint8_t>((e & 0xFF) / 8);
      std::uint32_t v = 0;
      for (std::uint8_t b = 0; b < bytes; ++b)
        v |= static_cast<std::uint32_t>(f.data[n++]) << (8 * b);
      std::uint32_t abort = 0;
      (void)od_write(static_cast<std::uint16_t>(e >> 16), static_cast<std::uint8_t>(e >> 8), v,
                     bytes, abort);
    }
  }
}

void SimCia402Drive::step(core::TimeNs now, double dt, bool power_stage) {
  if (bus_ == nullptr) return;
  CanFrame f;
  while (bus_->receive(f).is_ok()) handle(f, now);

  // Host heartbeat consumer: armed by the first heartbeat, a silence longer than the
  // configured time is a communication fault and stops the motor.
  const auto consumer_ms = static_cast<core::TimeNs>(consumer_ & 0xFFFF);
  if (consumer_ms > 0 && host_seen_ >= 0 && now - host_seen_ > core::from_ms(consumer_ms)) {
    host_seen_ = -1;
    ++counters_.host_heartbeat_timeouts;
    fault(co::kEmcyHeartbeat, now);
  }
  // Safe torque off: the power stage loses its supply; an enabled drive drops to switch on
  // disabled and reports it once.
  voltage_ = power_stage;
  if (!power_stage) {
    if (!sto_reported_ &&
        (state_ == PowerState::kOperationEnabled || state_ == PowerState::kSwitchedOn ||
         state_ == PowerState::kReadyToSwitchOn)) {
      emcy(co::kEmcyPowerStage, now);
      state_ = PowerState::kSwitchOnDisabled;
    }
    sto_reported_ = true;
  } else {
    sto_reported_ = false;
  }

  // Motor: profile toward the set point, first-order lag behind the profile.
  const bool torque = power_stage && (state_ == PowerState::kOperationEnabled ||
                                      state_ == PowerState::kQuickStopActive ||
                                      state_ == PowerState::kFaultReactionActive);
  double set = 0.0;
  if (state_ == PowerState::kOperationEnabled &&
      (mode_ == co::kModeProfileVelocity || mode_ == co::kModeCyclicVelocity)) {
    set = std::clamp(static_cast<double>(target_), -static_cast<double>(cfg_.max_velocity),
                     static_cast<double>(cfg_.max_velocity));
  }
  if (torque) {
    const bool speeding_up = std::fabs(set) > std::fabs(profile_) && set * profile_ >= 0.0;
    const double a = (state_ == PowerState::kQuickStopActive ? quick_decel_
                      : speeding_up                          ? accel_
                                                             : decel_) *
                     dt;
    profile_ += std::clamp(set - profile_, -a, a);
    velocity_ += (profile_ - velocity_) * std::min(1.0, dt / cfg_.time_constant);
  } else {
    profile_ = velocity_;
    velocity_ -= velocity_ * std::min(1.0, dt / cfg_.coast_time_constant);
  }
  // Standstill window: below 20 counts/s with a zero set point the motor is at rest.
  if (std::fabs(velocity_) < 20.0 && set == 0.0 && std::fabs(profile_) < 20.0) velocity_ = 0.0;
  position_ += velocity_ * dt;
  if (position_ > 2147483647.0) position_ -= 4294967296.0;  // the encoder register wraps
  if (position_ < -2147483648.0) position_ += 4294967296.0;
  if (state_ == PowerState::kQuickStopActive && velocity_ == 0.0)
    state_ = PowerState::kSwitchOnDisabled;
  if (state_ == PowerState::kFaultReactionActive && (velocity_ == 0.0 || !torque))
    state_ = PowerState::kFault;

  // Heartbeat and timer-driven TPDOs.
  if (heartbeat_ms_ > 0 && now >= next_heartbeat_) {
    next_heartbeat_ = now + core::from_ms(heartbeat_ms_);
    if (!silenced_) send(co::heartbeat_frame(cfg_.node_id, nmt_));
  }
  if (nmt_ == co::NmtState::kOperational) {
    for (Pdo& p : tpdo_) {
      if ((p.cob_id & co::kPdoDisabled) != 0 || p.type < 254 || p.event_ms == 0) continue;
      if (now >= p.next_event) {
        p.next_event = now + core::from_ms(p.event_ms);
        send_tpdo(p);
      }
    }
  }
}

}  // namespace strider::hal::sim
