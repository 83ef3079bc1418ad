#include "strider/hal/canopen/cia402_master.hpp"

#include <cmath>
#include <initializer_list>

namespace strider::hal::canopen {

namespace {
constexpr core::TimeNs kRetryPause = core::from_ms(1000);
constexpr core::TimeNs kFaultResetPause = core::from_ms(500);

// RPDO1 as mapped at start-up: controlword, then target velocity (counts/s).
CanFrame rpdo1(std::uint8_t node, std::uint16_t controlword, std::int32_t target) {
  CanFrame f;
  f.id = kRpdo1 + node;
  f.dlc = 6;
  put_u16(f.data, controlword);
  put_u32(f.data + 2, static_cast<std::uint32_t>(target));
  return f;
}
}  // namespace

core::Status Cia402Master::init(CanBus& bus, std::span<const DriveSpec> drives,
                                const MasterConfig& config) {
  if (drives.empty() || drives.size() > kMaxDrives) {
    return {core::StatusCode::kInvalidArgument, "between 1 and 8 drives per master"};
  }
  bus_ = &bus;
  cfg_ = config;
  count_ = drives.size();
  for (std::size_t i = 0; i < count_; ++i) {
    Drive& d = drives_[i];
    d = Drive{};
    d.spec = drives[i];
    if (d.spec.node_id < 1 || d.spec.node_id > 127 || d.spec.counts_per_rad <= 0.0) {
      return {core::StatusCode::kInvalidArgument, "drive node id or counts per radian"};
    }
    const std::uint8_t id = d.spec.node_id;
    auto add = [&d](std::uint16_t index, std::uint8_t sub, std::uint8_t size, std::uint32_t v) {
      d.steps[d.step_count++] = Step{index, sub, size, v, false, 0};
    };
    // First make sure it is a CiA 402 drive: device type 0x1000, low word = profile 402.
    d.steps[d.step_count++] = Step{kDeviceType, 0, 4, 402, true, 0xFFFF};
    add(kProducerHeartbeat, 0, 2, cfg_.drive_heartbeat_ms);
    add(kConsumerHeartbeat, 1, 4,
        static_cast<std::uint32_t>(cfg_.host_node_id) << 16 | cfg_.host_heartbeat_timeout_ms);
    add(kModesOfOperation, 0, 1, static_cast<std::uint8_t>(cfg_.mode));
    add(kProfileAcceleration, 0, 4, cfg_.profile_accel);
    add(kProfileDeceleration, 0, 4, cfg_.profile_accel);
    add(kQuickStopDeceleration, 0, 4, cfg_.quick_stop_decel);
    // The CiA 301 remapping sequence: disable the PDO, zero its mapping count, write the
    // entries, set the count, the transmission type, and enable it again.
    auto map_pdo = [&add](std::uint16_t comm, std::uint16_t map, std::uint32_t cob,
                          std::initializer_list<std::uint32_t> entries, std::uint8_t type) {
      add(comm, 1, 4, kPdoDisabled | cob);
      add(map, 0, 1, 0);
      std::uint8_t sub = 0;
      for (std::uint32_t e : entries) add(map, ++sub, 4, e);
      add(map, 0, 1, sub);
      add(comm, 2, 1, type);
      add(comm, 1, 4, cob);
    };
    static_assert(kMaxSteps >= 7 + 7 + 7 + 6, "room for the whole start-up sequence");
    // TPDOs on every SYNC, or on the drive's event timer (sub 5, ms) without SYNC.
    const std::uint8_t tpdo_type = cfg_.sync ? 1 : 255;
    // RPDO1: controlword + target velocity, acted on at receipt (type 255).
    map_pdo(kRpdoComm, kRpdoMap, kRpdo1 + id,
            {map_entry(kControlword, 0, 16), map_entry(kTargetVelocity, 0, 32)}, 255);
    // TPDO1: statusword + velocity actual; TPDO2: position actual; both on every SYNC.
    map_pdo(kTpdoComm, kTpdoMap, kTpdo1 + id,
            {map_entry(kStatusword, 0, 16), map_entry(kVelocityActual, 0, 32)}, tpdo_type);
    map_pdo(kTpdoComm + 1, kTpdoMap + 1, kTpdo2 + id, {map_entry(kPositionActual, 0, 32)},
            tpdo_type);
    if (!cfg_.sync) {
      add(kTpdoComm, 5, 2, cfg_.tpdo_period_ms);
      add(kTpdoComm + 1, 5, 2, cfg_.tpdo_period_ms);
    }
  }
  started_ = false;
  return core::Status::ok();
}

void Cia402Master::command(std::span<const double> wheel_velocity, DriveRequest request) {
  const bool quick = request == DriveRequest::kQuickStop;
  if (quick && !quick_stop_) ++counters_.quick_stops;
  quick_stop_ = quick;
  enable_ = request == DriveRequest::kEnable;
  for (std::size_t i = 0; i < count_; ++i) {
    drives_[i].target = i < wheel_velocity.size() && enable_ ? wheel_velocity[i] : 0.0;
  }
}

void Cia402Master::emergency_stop() {
  for (std::size_t i = 0; i < count_; ++i) {
    if (bus_->send(rpdo1(drives_[i].spec.node_id, kCwQuickStop, 0)).is_ok()) {
      counters_.estop_frames.fetch_add(1, std::memory_order_relaxed);
    }
  }
}

void Cia402Master::release() {
  for (std::size_t i = 0; i < count_; ++i) {
    send(rpdo1(drives_[i].spec.node_id, kCwDisableVoltage, 0));
    send(nmt_frame(NmtCommand::kPreOperational, drives_[i].spec.node_id));
  }
  enable_ = false;
  quick_stop_ = false;
}

AxisStatus Cia402Master::axis(std::size_t i) const {
  const DriveStatus& st = drives_[i].status;
  AxisStatus a;
  a.phase = st.phase;
  a.enabled = st.phase == DrivePhase::kOperational && st.power == PowerState::kOperationEnabled;
  a.velocity = st.velocity;
  a.position = st.position;
  a.feedback_stamp = st.feedback_stamp;
  a.position_stamp = st.position_stamp;
  a.fault_code = st.last_emcy;
  return a;
}

std::size_t Cia402Master::receive_filters(std::span<CanFilter> out) const {
  // The low 7 bits of every CANopen COB-ID carry the node: one filter per drive passes its
  // EMCY, TPDOs, SDO replies and heartbeat (RTR and extended frames too, to be counted).
  std::size_t n = 0;
  for (std::size_t i = 0; i < count_ && n < out.size(); ++i) {
    out[n++] = CanFilter{drives_[i].spec.node_id, 0x7F};
  }
  return n;
}

void Cia402Master::send(const CanFrame& f) {
  if (!bus_->send(f).is_ok()) ++counters_.tx_failures;
}

void Cia402Master::enter(Drive& d, DrivePhase p, core::TimeNs now) {
  d.status.phase = p;
  d.phase_since = now;
  d.sdo_pending = false;
  d.tries = 0;
  if (p == DrivePhase::kConfiguring) d.step = 0;
  if (p == DrivePhase::kEnabling) d.transition_since = now;
}

void Cia402Master::restart(Drive& d, core::TimeNs now) {
  d.last_heartbeat = -1;
  d.status.feedback_stamp = -1;
  d.status.position_stamp = -1;
  d.have_position = false;
  send(nmt_frame(NmtCommand::kResetCommunication, d.spec.node_id));
  enter(d, DrivePhase::kWaitBoot, now);
}

void Cia402Master::handle(const CanFrame& f, core::TimeNs now) {
  ++counters_.frames_rx;
  if ((f.flags & (CanFrame::kError | CanFrame::kRemote | CanFrame::kExtended)) != 0) {
    ++counters_.ignored;
    return;
  }
  const std::uint32_t fn = f.id & 0x780;
  const auto node = static_cast<std::uint8_t>(f.id & 0x7F);
  Drive* d = nullptr;
  for (std::size_t i = 0; i < count_; ++i) {
    if (drives_[i].spec.node_id == node) d = &drives_[i];
  }
  if (d == nullptr || node == 0) {
    if (f.id != kSync && f.id != kHeartbeat + cfg_.host_node_id) ++counters_.unexpected;
    return;
  }
  DriveStatus& st = d->status;
  if (fn == kHeartbeat) {
    if (f.dlc != 1) {
      ++counters_.malformed;
      return;
    }
    if (f.data[0] == static_cast<std::uint8_t>(NmtState::kBootUp)) {
      if (st.phase != DrivePhase::kWaitBoot) ++counters_.boots;  // it rebooted on its own
      enter(*d, DrivePhase::kConfiguring, now);
      d->last_heartbeat = -1;
      d->have_position = false;
      return;
    }
    d->last_heartbeat = now;
    if (st.phase == DrivePhase::kLost) {
      restart(*d, now);  // back: configure from scratch
    } else if ((st.phase == DrivePhase::kEnabling || st.phase == DrivePhase::kOperational ||
                st.phase == DrivePhase::kFault) &&
               f.data[0] != static_cast<std::uint8_t>(NmtState::kOperational)) {
      // It left NMT operational (its own communication error behaviour, or another master):
      // its PDOs are dead. Start it again; the power state machine follows.
      ++counters_.nmt_restarts;
      send(nmt_frame(NmtCommand::kStart, node));
    }
    return;
  }
  if (fn == kEmcy) {
    if (f.dlc != 8) {
      ++counters_.malformed;
      return;
    }
    ++counters_.emcy;
    st.last_emcy = get_u16(f.data);
    return;
  }
  if (fn == kTpdo1) {
    if (f.dlc < 6) {
      ++counters_.malformed;
      return;
    }
    st.statusword = get_u16(f.data);
    st.power = decode_statusword(st.statusword);
    const auto raw = static_cast<std::int32_t>(get_u32(f.data + 2));
    st.velocity = d->spec.direction * raw / d->spec.counts_per_rad;
    st.feedback_stamp = now;
    return;
  }
  if (fn == kTpdo2) {
    if (f.dlc < 4) {
      ++counters_.malformed;
      return;
    }
    const auto raw = static_cast<std::int32_t>(get_u32(f.data));
    if (d->have_position) {
      // Unwrap the 32-bit encoder register: the difference is taken modulo 2^32.
      const auto delta = static_cast<std::int32_t>(
          static_cast<std::uint32_t>(raw) - static_cast<std::uint32_t>(d->last_raw_position));
      st.position += d->spec.direction * delta / d->spec.counts_per_rad;
    }
    d->last_raw_position = raw;
    d->have_position = true;
    st.position_stamp = f.stamp > 0 ? f.stamp : now;
    return;
  }
  if (fn == kSdoResponse) {
    if (f.dlc != 8 || !d->sdo_pending || st.phase != DrivePhase::kConfiguring) {
      ++counters_.sdo_mismatched;
      return;
    }
    const Step& s = d->steps[d->step];
    if (get_u16(f.data + 1) != s.index || f.data[3] != s.sub) {
      ++counters_.sdo_mismatched;  // stale reply to an earlier request, or another object
      return;
    }
    if (f.data[0] == kSdoAbort) {
      ++counters_.sdo_aborts;
      st.last_abort = get_u32(f.data + 4);
      enter(*d, DrivePhase::kFailed, now);
      return;
    }
    if (s.upload) {
      // An expedited upload reply: 0x43 | (4 - n) << 2 with the size bit, or 0x42 unsized.
      if ((f.data[0] & 0xE2) != 0x42) {
        ++counters_.sdo_mismatched;
        return;
      }
      if ((get_u32(f.data + 4) & s.value_mask) != s.value) {
        st.last_abort = kAbortGeneral;  // not the device we were told it is
        enter(*d, DrivePhase::kFailed, now);
        return;
      }
    } else if (f.data[0] != kSdoDownloadResponse) {
      ++counters_.sdo_mismatched;
      return;
    }
    d->sdo_pending = false;
    d->tries = 0;
    if (++d->step == d->step_count) {
      send(nmt_frame(NmtCommand::kStart, node));
      enter(*d, DrivePhase::kEnabling, now);
    }
  }
}

void Cia402Master::advance(Drive& d, core::TimeNs now) {
  DriveStatus& st = d.status;
  switch (st.phase) {
    case DrivePhase::kWaitBoot:
      if (now - d.phase_since > cfg_.boot_timeout) enter(d, DrivePhase::kFailed, now);
      return;
    case DrivePhase::kFailed:
    case DrivePhase::kLost:
      if (now - d.phase_since > kRetryPause) restart(d, now);
      return;
    case DrivePhase::kConfiguring: {
      if (d.sdo_pending && now - d.sdo_sent > cfg_.sdo_timeout) {
        ++counters_.sdo_timeouts;
        d.sdo_pending = false;
        if (++d.tries > cfg_.sdo_retries) {
          st.last_abort = kAbortTimeout;
          enter(d, DrivePhase::kFailed, now);
          return;
        }
      }
      if (!d.sdo_pending) {
        const Step& s = d.steps[d.step];
        send(s.upload ? sdo_upload(d.spec.node_id, s.index, s.sub)
                      : sdo_download(d.spec.node_id, s.index, s.sub, s.value, s.size));
        d.sdo_pending = true;
        d.sdo_sent = now;
      }
      break;
    }
    case DrivePhase::kEnabling:
    case DrivePhase::kOperational:
    case DrivePhase::kFault:
      break;
  }
  if (d.last_heartbeat >= 0 && now - d.last_heartbeat > cfg_.drive_heartbeat_timeout) {
    ++counters_.heartbeat_losses;
    // A drive that stopped beating may still be listening and still turning its wheel: order
    // it out of operational (CiA 402 drives quick-stop on that) before giving up on it.
    send(nmt_frame(NmtCommand::kStop, d.spec.node_id));
    enter(d, DrivePhase::kLost, now);
    return;
  }
  if (st.phase == DrivePhase::kConfiguring) return;

  // Power state machine: one transition per command, toward operation enabled when enabled,
  // toward switched on (no torque) otherwise.
  PowerState p = st.feedback_stamp >= 0 ? st.power : PowerState::kNotReadyToSwitchOn;
  if (p != d.transition_from) {
    d.transition_from = p;
    d.transition_since = now;
  }
  std::uint16_t cw = d.controlword;
  bool settled = false;
  if (quick_stop_) {
    // Quick stop: from operation enabled the drive ramps down at 0x6085 by itself and then
    // drops torque; hold the command there. Elsewhere there is no torque: stay ready.
    // Faults stay latched until the request changes (the operator re-enables).
    settled = true;
    switch (p) {
      case PowerState::kOperationEnabled:
      case PowerState::kQuickStopActive:
        cw = kCwQuickStop;
        break;
      case PowerState::kFault:
      case PowerState::kFaultReactionActive:
      case PowerState::kNotReadyToSwitchOn:
        cw = kCwDisableVoltage;
        break;
      default:
        cw = kCwShutdown;
        break;
    }
    p = PowerState::kNotReadyToSwitchOn;  // skips the walk below
  }
  switch (p) {
    case PowerState::kSwitchOnDisabled:
      cw = kCwShutdown;
      break;
    case PowerState::kReadyToSwitchOn:
      cw = kCwSwitchOn;
      settled = !enable_;
      break;
    case PowerState::kSwitchedOn:
      cw = enable_ ? kCwEnableOperation : kCwSwitchOn;
      settled = !enable_;
      break;
    case PowerState::kOperationEnabled:
      cw = enable_ ? kCwEnableOperation : kCwSwitchOn;
      settled = enable_;
      break;
    case PowerState::kQuickStopActive:
      cw = kCwDisableVoltage;
      break;
    case PowerState::kFault:
      // Fault reset acts on a rising edge of bit 7: low first, then high, then wait.
      if ((d.controlword & kCwFaultReset) != 0) {
        cw = kCwDisableVoltage;
      } else if (now - d.transition_since >= kFaultResetPause ||
                 d.controlword != kCwDisableVoltage) {
        cw = kCwFaultReset;
        ++counters_.fault_resets;
      }
      break;
    case PowerState::kFaultReactionActive:
    case PowerState::kNotReadyToSwitchOn:
      settled = true;  // the drive is busy (or silent): nothing to command yet
      break;
  }
  if (!settled && now - d.transition_since > cfg_.transition_timeout) {
    ++counters_.transition_timeouts;
    d.transition_since = now;
  }
  d.controlword = cw;
  const PowerState actual = st.feedback_stamp >= 0 ? st.power : PowerState::kNotReadyToSwitchOn;
  if (actual == PowerState::kFault || actual == PowerState::kFaultReactionActive) {
    st.phase = DrivePhase::kFault;
  } else if (actual == PowerState::kOperationEnabled ||
             (!enable_ &&
              (actual == PowerState::kSwitchedOn || actual == PowerState::kReadyToSwitchOn))) {
    st.phase = DrivePhase::kOperational;
  } else {
    st.phase = DrivePhase::kEnabling;
  }

  const double counts = enable_ && actual == PowerState::kOperationEnabled
                            ? d.target * d.spec.counts_per_rad * d.spec.direction
                            : 0.0;
  const double clamped = std::fmax(-2147483647.0, std::fmin(2147483647.0, counts));
  send(rpdo1(d.spec.node_id, cw, static_cast<std::int32_t>(std::lround(clamped))));
}

void Cia402Master::update(core::TimeNs now) {
  CanFrame f;
  if (!started_) {
    // Whatever arrived before the master started is history: reset every drive and start.
    while (bus_->receive(f).is_ok()) ++counters_.frames_rx;
    for (std::size_t i = 0; i < count_; ++i) restart(drives_[i], now);
    next_host_heartbeat_ = now;
    started_ = true;
  }
  while (bus_->receive(f).is_ok()) handle(f, now);
  for (std::size_t i = 0; i < count_; ++i) advance(drives_[i], now);
  if (cfg_.sync) {
    CanFrame sync;
    sync.id = kSync;
    sync.dlc = 0;
    send(sync);
  }
  if (now >= next_host_heartbeat_) {
    next_host_heartbeat_ = now + cfg_.host_heartbeat_period;
    send(heartbeat_frame(cfg_.host_node_id, NmtState::kOperational));
  }
}

bool Cia402Master::all_ready(core::TimeNs now, bool enabled) const {
  for (std::size_t i = 0; i < count_; ++i) {
    const DriveStatus& s = drives_[i].status;
    if (s.phase != DrivePhase::kOperational || s.feedback_stamp < 0 ||
        now - s.feedback_stamp > cfg_.feedback_timeout ||
        (enabled && s.power != PowerState::kOperationEnabled)) {
      return false;
    }
  }
  return true;
}

}  // namespace strider::hal::canopen
