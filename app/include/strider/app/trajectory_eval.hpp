#pragma once
// Scoring a pose estimate against the simulator's true trajectory (the report's localization
// block, docs/localization.md). Absolute trajectory error (ATE): the estimate against the true
// pose at the same time, in the map frame (the start pose is given, so no alignment). Relative
// pose error (RPE): the estimated motion over every stretch of `rpe_distance` metres of true
// travel against the true motion, so slow drift and local jitter are told apart.
#include <cstddef>
#include <vector>

#include "strider/core/geometry.hpp"
#include "strider/core/time.hpp"

namespace strider::app {

struct StampedPose {
  core::TimeNs t = 0;
  core::Pose2 pose{};
};

struct TrajectoryError {
  std::size_t samples = 0;  // estimates inside the true trajectory's time span
  double ate_rmse_m = 0.0, ate_mean_m = 0.0, ate_max_m = 0.0;
  double yaw_rmse_deg = 0.0, yaw_max_deg = 0.0;
  std::size_t rpe_pairs = 0;
  double rpe_trans_m = 0.0, rpe_rot_deg = 0.0;  // means over the pairs
};

// Both in time order; the truth is interpolated linearly (yaw on the circle) at each estimate.
[[nodiscard]] TrajectoryError trajectory_error(const std::vector<StampedPose>& estimate,
                                               const std::vector<StampedPose>& truth,
                                               double rpe_distance = 1.0);

}  // namespace strider::app
