#pragma once
// Registers sensor data into the world frame: 2D scans and spinning-lidar batches become world
// points in a buffer sized at init. With a pose history every point is placed with the robot
// pose at its own timestamp (de-skew); the fixed-pose forms serve tests and static sensors.
#include <cstddef>
#include <cstdint>

#include "strider/core/arena.hpp"
#include "strider/core/fixed_vector.hpp"
#include "strider/core/geometry.hpp"
#include "strider/hal/laser_scanner.hpp"
#include "strider/hal/spinning_lidar.hpp"
#include "strider/perception/pose_history.hpp"

namespace strider::perception {

struct WorldPoint {
  float x, y, z;
  float intensity;
  core::TimeNs stamp;
  std::uint16_t sensor;
};

class ScanProjector {
 public:
  [[nodiscard]] bool init(core::Arena& arena, std::size_t max_points) {
    return points_.init(arena, max_points);
  }

  // Appends the scan's valid returns; returns how many were added.
  std::size_t add_scan(const hal::LaserScannerInfo& info, const hal::LaserScan& scan,
                       const core::Pose3& world_from_sensor, std::uint16_t sensor);
  std::size_t add_lidar(const hal::LidarBatch& batch, const core::Pose3& world_from_sensor,
                        std::uint16_t sensor);
  // De-skewed: the robot pose of each point from `history` at the point's time, then `mount`
  // (robot from sensor).
  std::size_t add_scan(const hal::LaserScannerInfo& info, const hal::LaserScan& scan,
                       const PoseHistory& history, const core::Pose3& mount, std::uint16_t sensor);
  std::size_t add_lidar(const hal::LidarBatch& batch, const PoseHistory& history,
                        const core::Pose3& mount, std::uint16_t sensor);
  void clear() { points_.clear(); }

  [[nodiscard]] const core::FixedVector<WorldPoint>& points() const { return points_; }
  [[nodiscard]] std::uint64_t invalid_returns() const { return invalid_; }
  [[nodiscard]] std::uint64_t dropped() const { return dropped_; }

 private:
  core::FixedVector<WorldPoint> points_;
  std::uint64_t invalid_ = 0;
  std::uint64_t dropped_ = 0;  // buffer full
};

}  // namespace strider::perception
