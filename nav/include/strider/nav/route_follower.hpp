#pragma once
// Pure-pursuit route follower: steers toward the point one look-ahead distance down the route
// from the robot's projection on it, turns in place when the heading error is large, and stops
// at the last waypoint. The stand-in for the planners until navigation plans its own way.
#include <cstddef>

#include "strider/core/arena.hpp"
#include "strider/core/fixed_vector.hpp"
#include "strider/core/geometry.hpp"
#include "strider/nav/command_limiter.hpp"

namespace strider::nav {

struct FollowerParams {
  double speed = 0.3;            // m/s cruise
  double lookahead = 0.8;        // m
  double goal_tolerance = 0.25;  // m at the last waypoint
  double max_yaw_rate = 0.8;     // rad/s
  double turn_in_place = 0.9;    // rad of heading error above which the robot turns in place
};

struct Waypoint {
  double x = 0, y = 0;
};

class RouteFollower {
 public:
  [[nodiscard]] bool init(core::Arena& arena, std::size_t max_waypoints, const FollowerParams& p);
  // The route starts at `start` (the robot's initial position) and runs through the waypoints.
  [[nodiscard]] bool set_route(const Waypoint& start, const Waypoint* points, std::size_t n);
  [[nodiscard]] VelocityCommand update(const core::Pose2& pose);

  [[nodiscard]] bool done() const { return done_; }
  [[nodiscard]] double route_length() const { return length_; }
  // Route length covered by the robot's projection, 0..1.
  [[nodiscard]] double progress() const { return length_ > 0.0 ? covered_ / length_ : 1.0; }
  [[nodiscard]] std::size_t segment() const { return segment_; }

 private:
  FollowerParams p_{};
  core::FixedVector<Waypoint> route_;
  core::FixedVector<double> cumulative_;  // route length at each vertex
  std::size_t segment_ = 0;               // the segment the robot projects onto
  double length_ = 0.0;
  double covered_ = 0.0;
  bool done_ = false;
};

}  // namespace strider::nav
