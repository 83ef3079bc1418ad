#include "strider/hal/sim/sim_gpio.hpp"

namespace strider::hal::sim {

void SimGpioInput::set(bool active) {
  if (active_.exchange(active) == active) return;
  lock();
  const bool pushed = edges_.try_push(GpioEdge{clock_.now(), active});
  unlock();
  if (!pushed) ++edges_lost_;
}

core::Status SimGpioInput::read_level(bool& active) {
  if (failed_.load(std::memory_order_relaxed)) {
    return {core::StatusCode::kIoError, "simulated GPIO line failed"};
  }
  active = active_.load(std::memory_order_relaxed);
  return core::Status::ok();
}

core::Status SimGpioInput::read_edge(GpioEdge& edge) {
  if (failed_.load(std::memory_order_relaxed)) {
    return {core::StatusCode::kIoError, "simulated GPIO line failed"};
  }
  lock();
  const bool got = edges_.try_pop(edge);
  unlock();
  return got ? core::Status::ok() : core::Status::no_data();
}

}  // namespace strider::hal::sim
