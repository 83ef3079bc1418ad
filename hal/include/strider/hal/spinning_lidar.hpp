#pragma once
// Multi-channel spinning lidar (Leishen C16, Velodyne VLP-16). Points come in sensor frame with
// their own time, so a sweep can be de-skewed against the pose stream.
#include <cstdint>
#include <span>

#include "strider/core/status.hpp"
#include "strider/core/time.hpp"

namespace strider::hal {

struct LidarPoint {
  float x, y, z;       // m, sensor frame
  float intensity;     // 0..255
  std::int32_t dt_ns;  // time relative to the batch stamp
  std::uint16_t ring;  // laser channel
  std::uint16_t azimuth_centideg;
};

struct SpinningLidarInfo {
  std::uint16_t channels = 0;
  std::uint32_t max_points_per_batch = 0;  // consumers size their buffers with this
  float rpm = 0.0F;
  float range_min = 0.0F;
  float range_max = 0.0F;
};

struct LidarBatch {
  core::TimeNs stamp = 0;
  std::uint32_t count = 0;
  bool sweep_complete = false;   // the batch closes a revolution
  std::span<LidarPoint> points;  // capacity >= info().max_points_per_batch
};

class SpinningLidar {
 public:
  virtual ~SpinningLidar() = default;
  [[nodiscard]] virtual const SpinningLidarInfo& info() const = 0;
  [[nodiscard]] virtual core::Status read(LidarBatch& batch) = 0;
};

}  // namespace strider::hal
