#pragma once
// CARMEN logs (the Radish / Freiburg benchmark format): FLASER and ROBOTLASER1 scans with the
// odometry pose stamped on each, ODOM lines checked and counted, everything else skipped. A
// malformed line stops the read with its number and why. Tool code: it allocates.
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "strider/perception/slam2d.hpp"

namespace strider::app {

struct CarmenScan {
  double stamp = 0.0;  // ipc_timestamp, s
  std::vector<float> ranges;
  double angle_min = 0.0, angle_increment = 0.0;
  double max_range = 0.0;  // readings at or above it are no return (0: unknown)
  double odom_x = 0.0, odom_y = 0.0, odom_theta = 0.0;  // the robot's odometry pose
  double laser_x = 0.0;  // the lidar ahead of the robot (ROBOTLASER1 poses)
};

struct CarmenLog {
  std::vector<CarmenScan> scans;
  std::size_t odom_lines = 0, skipped_lines = 0;
};

// The estimator's view of a scan (pointing into s); sensor_x < -100 keeps the log's own offset.
[[nodiscard]] perception::LaserScan to_laser_scan(const CarmenScan& s, double sensor_x = -1000.0);

// The estimator's parameters for a logged robot: scans + wheel odometry, no gyro. Such
// odometry turns far worse than the scan match (MIT CSAIL: 2.9 degrees of rotation error on the
// short relations against the match's 0.4), so the refinement is not pulled towards its turn
// and only weakly towards its translation; chosen on the first half of the MIT CSAIL relations
// (docs/localization.md). Capacities from the log's size.
[[nodiscard]] perception::SlamParams log_slam_params(std::size_t scans, std::size_t max_beams);

// False with "line N: why" in error.
[[nodiscard]] bool parse_carmen(std::string_view text, CarmenLog& out, std::string& error);

}  // namespace strider::app
