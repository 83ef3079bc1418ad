#pragma once
// Digital lines (libgpiod character device on Linux): e-stop inputs, enables, LEDs.
#include <cstdint>

#include "strider/core/status.hpp"
#include "strider/core/time.hpp"

namespace strider::hal {

struct GpioEdge {
  core::TimeNs stamp = 0;  // kernel event time on Linux
  bool rising = false;
};

class GpioInput {
 public:
  virtual ~GpioInput() = default;
  // Logical level (active-low lines are inverted by the backend). An error means the line
  // could not be read; safety code treats that as the unsafe value.
  [[nodiscard]] virtual core::Status read_level(bool& active) = 0;
  // Next pending edge, oldest first; kNoData when none.
  [[nodiscard]] virtual core::Status read_edge(GpioEdge& edge) = 0;

  // Edge hook: backends with their own event thread (libgpiod) call it from that thread the
  // moment an edge arrives, before any task runs: the e-stop's fast path. It must be quick
  // and thread-safe. A line that fails while watched calls it with a synthetic active edge.
  // Backends without one (the simulation, polled from its task) refuse with kUnavailable.
  using EdgeHook = void (*)(void* context, const GpioEdge& edge);
  [[nodiscard]] virtual core::Status set_edge_hook(EdgeHook /*hook*/, void* /*context*/) {
    return {core::StatusCode::kUnavailable, "this GPIO backend has no edge thread"};
  }
};

class GpioOutput {
 public:
  virtual ~GpioOutput() = default;
  [[nodiscard]] virtual core::Status write(bool active) = 0;
  [[nodiscard]] virtual bool last_written() const = 0;
};

}  // namespace strider::hal
