#include "strider/hal/sim/sim_can.hpp"

namespace strider::hal::sim {

SimCanBus* SimCanNetwork::attach(core::Arena& arena, std::size_t rx_capacity) {
  if (count_ == kMaxEndpoints) return nullptr;
  SimCanBus& ep = endpoints_[count_];
  if (!ep.rx_.init(arena, rx_capacity)) return nullptr;
  ep.net_ = this;
  ++count_;
  return &ep;
}

core::Status SimCanNetwork::deliver(const SimCanBus* from, const CanFrame& frame) {
  const CanBusState st = state();
  if (st == CanBusState::kBusOff || st == CanBusState::kDown) {
    return {core::StatusCode::kUnavailable, "CAN bus off"};
  }
  CanFrame stamped = frame;
  stamped.stamp = clock_.now();
  lock();
  for (std::size_t i = 0; i < count_; ++i) {
    SimCanBus& ep = endpoints_[i];
    if (&ep == from) continue;
    if (!ep.rx_.try_push(stamped)) {
      ++ep.counters_.rx_overruns;  // the receiver did not keep up: the frame is lost for it
      continue;
    }
    ++delivered_;
  }
  unlock();
  return core::Status::ok();
}

core::Status SimCanBus::send(const CanFrame& frame) {
  if (net_ == nullptr) return {core::StatusCode::kNotConnected, "endpoint not attached"};
  if (frame.dlc > 8) return {core::StatusCode::kInvalidArgument, "CAN DLC above 8"};
  const bool ext = (frame.flags & CanFrame::kExtended) != 0;
  if (frame.id > (ext ? 0x1FFFFFFFU : 0x7FFU)) {
    return {core::StatusCode::kInvalidArgument, "CAN id out of range"};
  }
  core::Status s = net_->deliver(this, frame);
  if (!s.is_ok()) ++counters_.tx_dropped;
  return s;
}

core::Status SimCanBus::receive(CanFrame& frame) {
  if (net_ == nullptr) return {core::StatusCode::kNotConnected, "endpoint not attached"};
  net_->lock();
  const bool got = rx_.try_pop(frame);
  net_->unlock();
  return got ? core::Status::ok() : core::Status::no_data();
}

CanBusState SimCanBus::state() const {
  return net_ == nullptr ? CanBusState::kDown : net_->state();
}

}  // namespace strider::hal::sim
