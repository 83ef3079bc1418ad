#include "strider/perception/scan_projector.hpp"

#include <cmath>

namespace strider::perception {

std::size_t ScanProjector::add_scan(const hal::LaserScannerInfo& info, const hal::LaserScan& scan,
                                    const core::Pose3& world_from_sensor, std::uint16_t sensor) {
  std::size_t added = 0;
  const bool has_i = scan.intensities.size() >= scan.count;
  for (std::uint32_t i = 0; i < scan.count; ++i) {
    const float r = scan.ranges[i];
    if (!std::isfinite(r) || r < info.range_min || r > info.range_max) {
      ++invalid_;
      continue;
    }
    const double a = info.angle_min + static_cast<double>(i) * info.angle_increment;
    const core::Vec3 p = world_from_sensor.apply({r * std::cos(a), r * std::sin(a), 0.0});
    const WorldPoint wp{static_cast<float>(p.x),
                        static_cast<float>(p.y),
                        static_cast<float>(p.z),
                        has_i ? scan.intensities[i] : 0.0F,
                        scan.stamp + static_cast<core::TimeNs>(i) * info.time_increment,
                        sensor};
    if (!points_.push_back(wp)) {
      dropped_ += scan.count - i;
      break;
    }
    ++added;
  }
  return added;
}

std::size_t ScanProjector::add_lidar(const hal::LidarBatch& batch,
                                     const core::Pose3& world_from_sensor, std::uint16_t sensor) {
  std::size_t added = 0;
  for (std::uint32_t i = 0; i < batch.count; ++i) {
    const hal::LidarPoint& lp = batch.points[i];
    if (!std::isfinite(lp.x) || !std::isfinite(lp.y) || !std::isfinite(lp.z)) {
      ++invalid_;
      continue;
    }
    const core::Vec3 p = world_from_sensor.apply({lp.x, lp.y, lp.z});
    const WorldPoint wp{static_cast<float>(p.x), static_cast<float>(p.y),
                        static_cast<float>(p.z), lp.intensity,
                        batch.stamp + lp.dt_ns,  sensor};
    if (!points_.push_back(wp)) {
      dropped_ += batch.count - i;
      break;
    }
    ++added;
  }
  return added;
}

}  // namespace strider::perception
