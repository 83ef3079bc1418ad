#include "strider/hal/sim/sim_gpio.hpp"

namespace strider::hal::sim {

void SimGpioInput::set(bool active) {
  if (active == active_) return;
  active_ = active;
  if (!edges_.try_push(GpioEdge{clock_.now(), active})) ++edges_lost_;
}

core::Status SimGpioInput::read_level(bool& active) {
  if (failed_) return {core::StatusCode::kIoError, "simulated GPIO line failed"};
  active = active_;
  return core::Status::ok();
}

core::Status SimGpioInput::read_edge(GpioEdge& edge) {
  if (failed_) return {core::StatusCode::kIoError, "simulated GPIO line failed"};
  return edges_.try_pop(edge) ? core::Status::ok() : core::Status::no_data();
}

}  // namespace strider::hal::sim
