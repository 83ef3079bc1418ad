#pragma once
// The device side of a USB gadget made with FunctionFS: a vendor-class interface with one bulk
// IN and one bulk OUT endpoint, whose bytes a simulated device answers (`strider sim-sensor
// scip --ffs DIR`). It is the libusb transport's peer in the target test bed: a device no
// kernel driver claims, found, reset and read by libusb alone.
#include <cstdio>
#include <string>

#include "strider/app/cli.hpp"
#include "strider/hal/clock.hpp"
#include "strider/hal/sim/sim_scip.hpp"

namespace strider::app {

// Writes the descriptors and strings to DIR/ep0 (a mounted functionfs instance), then serves
// `dev` on DIR/ep1 (IN) and DIR/ep2 (OUT) until `seconds` pass or a stop is requested. The
// gadget is bound to its UDC by the caller once DIR/ep1 exists. Exit code as a command's.
int serve_scip_ffs(const std::string& dir, hal::sim::SimScipDevice& dev, const hal::Clock& clock,
                   double seconds, const CliSignals& signals, std::FILE* out, std::FILE* err);

}  // namespace strider::app
