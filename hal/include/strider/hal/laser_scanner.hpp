#pragma once
// 2D scanning laser range finder (e.g. Hokuyo UTM-30LX). The consumer owns the buffers: a
// LaserScan points at arrays of at least info().steps elements, allocated at init.
#include <cstdint>
#include <span>

#include "strider/core/status.hpp"
#include "strider/core/time.hpp"

namespace strider::hal {

struct LaserScannerInfo {
  std::uint32_t steps = 0;          // measurements per scan
  float angle_min = 0.0F;           // rad, first step, counter-clockwise from the sensor x axis
  float angle_increment = 0.0F;     // rad per step
  float range_min = 0.0F;           // m; closer readings are invalid
  float range_max = 0.0F;           // m
  core::TimeNs scan_period = 0;     // ns per revolution
  core::TimeNs time_increment = 0;  // ns between consecutive steps
  bool has_intensities = false;
};

struct LaserScan {
  core::TimeNs stamp = 0;   // time of step 0
  std::uint32_t count = 0;  // steps filled
  std::uint32_t sequence = 0;
  std::span<float> ranges;       // m; NaN marks an invalid return
  std::span<float> intensities;  // may be empty
};

class LaserScanner {
 public:
  virtual ~LaserScanner() = default;
  [[nodiscard]] virtual const LaserScannerInfo& info() const = 0;
  // Fills `scan` with the newest complete scan not yet read; kNoData when there is none.
  [[nodiscard]] virtual core::Status read_scan(LaserScan& scan) = 0;
};

}  // namespace strider::hal
