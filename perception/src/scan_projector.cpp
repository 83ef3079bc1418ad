#include "strider/perception/scan_projector.hpp"

#include <cmath>

namespace strider::perception {

namespace {

// The robot pose for a point time: one fixed pose, or the history (re-evaluated only when the
// time changes, since a lidar firing's points share it).
struct FixedPose {
  const core::Pose3* world_from_sensor;
  core::Vec3 apply(core::TimeNs /*t*/, const core::Vec3& p) const {
    return world_from_sensor->apply(p);
  }
};

struct HistoryPose {
  const PoseHistory* history;
  const core::Pose3* mount;
  mutable core::TimeNs t_cached = -1;
  mutable double x = 0, y = 0, c = 1, s = 0;
  core::Vec3 apply(core::TimeNs t, const core::Vec3& p) const {
    if (t != t_cached) {
      const core::Pose2 b = history->at(t);
      x = b.x;
      y = b.y;
      c = std::cos(b.yaw);
      s = std::sin(b.yaw);
      t_cached = t;
    }
    const core::Vec3 r = mount->apply(p);
    return {x + c * r.x - s * r.y, y + s * r.x + c * r.y, r.z};
  }
};

template <class PoseFn>
std::size_t project_scan(core::FixedVector<WorldPoint>& out, std::uint64_t& invalid,
                         std::uint64_t& dropped, const hal::LaserScannerInfo& info,
                         const hal::LaserScan& scan, const PoseFn& pose, std::uint16_t sensor) {
  std::size_t added = 0;
  const bool has_i = scan.intensities.size() >= scan.count;
  for (std::uint32_t i = 0; i < scan.count; ++i) {
    const float r = scan.ranges[i];
    if (!std::isfinite(r) || r < info.range_min || r > info.range_max) {
      ++invalid;
      continue;
    }
    const double a = info.angle_min + static_cast<double>(i) * info.angle_increment;
    const core::TimeNs t = scan.stamp + static_cast<core::TimeNs>(i) * info.time_increment;
    const core::Vec3 p = pose.apply(t, {r * std::cos(a), r * std::sin(a), 0.0});
    const WorldPoint wp{static_cast<float>(p.x),
                        static_cast<float>(p.y),
                        static_cast<float>(p.z),
                        has_i ? scan.intensities[i] : 0.0F,
                        t,
                        sensor};
    if (!out.push_back(wp)) {
      dropped += scan.count - i;
      break;
    }
    ++added;
  }
  return added;
}

template <class PoseFn>
std::size_t project_lidar(core::FixedVector<WorldPoint>& out, std::uint64_t& invalid,
                          std::uint64_t& dropped, const hal::LidarBatch& batch, const PoseFn& pose,
                          std::uint16_t sensor) {
  std::size_t added = 0;
  for (std::uint32_t i = 0; i < batch.count; ++i) {
    const hal::LidarPoint& lp = batch.points[i];
    if (!std::isfinite(lp.x) || !std::isfinite(lp.y) || !std::isfinite(lp.z)) {
      ++invalid;
      continue;
    }
    const core::TimeNs t = batch.stamp + lp.dt_ns;
    const core::Vec3 p = pose.apply(t, {lp.x, lp.y, lp.z});
    const WorldPoint wp{static_cast<float>(p.x),
                        static_cast<float>(p.y),
                        static_cast<float>(p.z),
                        lp.intensity,
                        t,
                        sensor};
    if (!out.push_back(wp)) {
      dropped += batch.count - i;
      break;
    }
    ++added;
  }
  return added;
}

}  // namespace

std::size_t ScanProjector::add_scan(const hal::LaserScannerInfo& info, const hal::LaserScan& scan,
                                    const core::Pose3& world_from_sensor, std::uint16_t sensor) {
  return project_scan(points_, invalid_, dropped_, info, scan, FixedPose{&world_from_sensor},
                      sensor);
}

std::size_t ScanProjector::add_scan(const hal::LaserScannerInfo& info, const hal::LaserScan& scan,
                                    const PoseHistory& history, const core::Pose3& mount,
                                    std::uint16_t sensor) {
  return project_scan(points_, invalid_, dropped_, info, scan, HistoryPose{&history, &mount},
                      sensor);
}

std::size_t ScanProjector::add_lidar(const hal::LidarBatch& batch,
                                     const core::Pose3& world_from_sensor, std::uint16_t sensor) {
  return project_lidar(points_, invalid_, dropped_, batch, FixedPose{&world_from_sensor}, sensor);
}

std::size_t ScanProjector::add_lidar(const hal::LidarBatch& batch, const PoseHistory& history,
                                     const core::Pose3& mount, std::uint16_t sensor) {
  return project_lidar(points_, invalid_, dropped_, batch, HistoryPose{&history, &mount}, sensor);
}

}  // namespace strider::perception
