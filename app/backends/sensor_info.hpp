#pragma once
// A laser scanner's geometry from its robot-file keys (the simulated Hokuyo and the SCIP
// driver's buffers are sized from the same numbers).
#include "strider/app/config.hpp"
#include "strider/hal/laser_scanner.hpp"

namespace strider::app {

inline hal::LaserScannerInfo scanner_info(const ScannerConfig& c) {
  constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
  hal::LaserScannerInfo in;
  in.steps = c.steps;
  const double fov = c.fov_deg * kDegToRad;
  in.angle_min = static_cast<float>(-0.5 * fov);
  in.angle_increment = static_cast<float>(fov / (c.steps - 1));
  in.range_min = static_cast<float>(c.range_min);
  in.range_max = static_cast<float>(c.range_max);
  in.scan_period = static_cast<core::TimeNs>(1e9 / c.rate_hz);
  // A UTM-30LX sweeps 1440 steps per revolution; the fan covers steps/1440 of the period.
  in.time_increment = in.scan_period / 1440;
  in.has_intensities = true;
  return in;
}

}  // namespace strider::app
