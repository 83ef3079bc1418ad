#include "strider/nav/route_follower.hpp"

#include <algorithm>
#include <cmath>

namespace strider::nav {

bool RouteFollower::init(core::Arena& arena, std::size_t max_waypoints, const FollowerParams& p) {
  p_ = p;
  return route_.init(arena, max_waypoints + 1) && cumulative_.init(arena, max_waypoints + 1);
}

bool RouteFollower::set_route(const Waypoint& start, const Waypoint* points, std::size_t n) {
  route_.clear();
  cumulative_.clear();
  if (!route_.push_back(start) || !cumulative_.push_back(0.0)) return false;
  for (std::size_t i = 0; i < n; ++i) {
    const Waypoint& a = route_.back();
    const double d = std::hypot(points[i].x - a.x, points[i].y - a.y);
    if (d < 1e-6) continue;
    if (!route_.push_back(points[i]) || !cumulative_.push_back(cumulative_.back() + d))
      return false;
  }
  length_ = cumulative_.back();
  segment_ = 0;
  covered_ = 0.0;
  done_ = route_.size() < 2;
  return true;
}

VelocityCommand RouteFollower::update(const core::Pose2& pose) {
  if (done_) return {};
  const std::size_t last = route_.size() - 1;
  // Advance the projection: the robot's closest point on the current or a later segment (a
  // window of two segments so a corner is not skipped).
  double best = 1e300;
  std::size_t best_seg = segment_;
  double best_t = 0.0;
  for (std::size_t s = segment_; s < std::min(last, segment_ + 2); ++s) {
    const Waypoint& a = route_[s];
    const Waypoint& b = route_[s + 1];
    const double ex = b.x - a.x, ey = b.y - a.y;
    const double len2 = ex * ex + ey * ey;
    const double t = std::clamp(((pose.x - a.x) * ex + (pose.y - a.y) * ey) / len2, 0.0, 1.0);
    const double d = std::hypot(a.x + t * ex - pose.x, a.y + t * ey - pose.y);
    if (d < best - 1e-9) {
      best = d;
      best_seg = s;
      best_t = t;
    }
  }
  segment_ = best_seg;
  const double seg_len = cumulative_[segment_ + 1] - cumulative_[segment_];
  covered_ = std::max(covered_, cumulative_[segment_] + best_t * seg_len);

  const Waypoint& goal = route_[last];
  const double to_goal = std::hypot(goal.x - pose.x, goal.y - pose.y);
  if (to_goal <= p_.goal_tolerance) {
    done_ = true;
    covered_ = length_;
    return {};
  }
  // Look-ahead point: `lookahead` further along the route than the projection.
  const double s_target = std::min(length_, covered_ + p_.lookahead);
  std::size_t k = segment_;
  while (k + 1 < last && cumulative_[k + 1] < s_target) ++k;
  const double seg = cumulative_[k + 1] - cumulative_[k];
  const double u = seg > 0.0 ? std::clamp((s_target - cumulative_[k]) / seg, 0.0, 1.0) : 1.0;
  const double tx = route_[k].x + u * (route_[k + 1].x - route_[k].x);
  const double ty = route_[k].y + u * (route_[k + 1].y - route_[k].y);

  const double dx = tx - pose.x, dy = ty - pose.y;
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  const double lx = c * dx + s * dy, ly = -s * dx + c * dy;
  const double heading_error = std::atan2(ly, lx);
  VelocityCommand cmd;
  if (std::fabs(heading_error) > p_.turn_in_place) {
    cmd.angular = std::copysign(p_.max_yaw_rate, heading_error);
    return cmd;
  }
  const double l2 = lx * lx + ly * ly;
  const double curvature = l2 > 1e-9 ? 2.0 * ly / l2 : 0.0;
  // Slow down for the last metre so the stop is gentle.
  cmd.linear = p_.speed * std::clamp(to_goal / 1.0, 0.3, 1.0);
  cmd.angular = std::clamp(cmd.linear * curvature, -p_.max_yaw_rate, p_.max_yaw_rate);
  return cmd;
}

}  // namespace strider::nav
