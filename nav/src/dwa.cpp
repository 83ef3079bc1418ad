#include "strider/nav/dwa.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <span>

namespace strider::nav {

namespace {

constexpr float kNoPath = 1e9F;

int sign(double v, double dead) {
  return v > dead ? 1 : (v < -dead ? -1 : 0);
}

}  // namespace

const char* step_mode_name(StepMode m) {
  switch (m) {
    case StepMode::kFine:
      return "fine";
    case StepMode::kCoarse:
      return "coarse";
    case StepMode::kHybrid:
      return "hybrid";
    case StepMode::kContinuous:
      return "continuous";
  }
  return "?";
}

bool parse_step_mode(const char* text, StepMode& out) {
  for (StepMode m :
       {StepMode::kFine, StepMode::kCoarse, StepMode::kHybrid, StepMode::kContinuous}) {
    if (std::strcmp(text, step_mode_name(m)) == 0) {
      out = m;
      return true;
    }
  }
  return false;
}

bool DwaPlanner::init(core::Arena& arena, const DwaParams& p) {
  if (p.v_samples < 2 || p.w_samples < 2 || !(p.sim_time > 0.0) || !(p.fine_step > 0.0) ||
      !(p.coarse_step >= p.fine_step) || !(p.fine_angle > 0.0) ||
      !(p.coarse_angle >= p.fine_angle) || p.field_cells < 16) {
    return false;
  }
  p_ = p;
  r_in_ = std::min(p.half_length, p.half_width);
  r_circ_ = std::hypot(p.half_length, p.half_width);
  const auto cells =
      static_cast<std::size_t>(p.field_cells) * static_cast<std::size_t>(p.field_cells);
  return path_.init(arena, p.max_path) && cum_.init(arena, p.max_path) &&
         field_.init(arena, cells) && field_.resize(cells);
}

bool DwaPlanner::set_path(const Waypoint* points, std::size_t n) {
  path_.clear();
  cum_.clear();
  nearest_ = 0;
  if (n > path_.capacity()) return false;
  double total = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0) total += std::hypot(points[i].x - points[i - 1].x, points[i].y - points[i - 1].y);
    (void)path_.push_back(points[i]);
    (void)cum_.push_back(total);
  }
  return true;
}

double DwaPlanner::remaining() const {
  return path_.empty() ? 0.0 : cum_.back() - cum_[nearest_];
}

void DwaPlanner::step_for(float d0, double& ds, double& dth) const {
  const DwaParams& p = p_;
  switch (p.mode) {
    case StepMode::kFine:
      ds = p.fine_step;
      dth = p.fine_angle;
      return;
    case StepMode::kCoarse:
      ds = p.coarse_step;
      dth = p.coarse_angle;
      return;
    case StepMode::kHybrid: {
      const bool near = d0 < p.switch_distance;
      ds = near ? p.fine_step : p.coarse_step;
      dth = near ? p.fine_angle : p.coarse_angle;
      return;
    }
    case StepMode::kContinuous: {
      ds = std::clamp(static_cast<double>(d0) - r_in_, p.fine_step, p.coarse_step);
      const double span = p.coarse_step - p.fine_step;
      const double frac = span > 0.0 ? (ds - p.fine_step) / span : 0.0;
      dth = p.fine_angle + frac * (p.coarse_angle - p.fine_angle);
      return;
    }
  }
}

bool DwaPlanner::footprint_collides(const core::Pose2& pose, const Costmap& map) const {
  // Lethal cells whose centre lies within the rectangle grown by half a cell's diagonal.
  const HalfSizes grown = grown_half_sizes(map.resolution());
  const double hl = grown.length, hw = grown.width;
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  const double ex = std::fabs(c) * hl + std::fabs(s) * hw;
  const double ey = std::fabs(s) * hl + std::fabs(c) * hw;
  const int x0 = map.cell_x(pose.x - ex), x1 = map.cell_x(pose.x + ex);
  const int y0 = map.cell_y(pose.y - ey), y1 = map.cell_y(pose.y + ey);
  for (int gy = y0; gy <= y1; ++gy) {
    for (int gx = x0; gx <= x1; ++gx) {
      const double dx = map.world_x(gx) - pose.x, dy = map.world_y(gy) - pose.y;
      const double lx = c * dx + s * dy, ly = -s * dx + c * dy;
      if (std::fabs(lx) > hl || std::fabs(ly) > hw) continue;
      if (!map.contains(gx, gy) || map.cost(gx, gy) == kCostLethal) return true;
    }
  }
  return false;
}

void DwaPlanner::make_cover(double res) {
  // footprint_collides counts lethal cell centres within the grown rectangle.
  const HalfSizes grown = grown_half_sizes(res);
  const double hl = grown.length, hw = grown.width;
  // Enough discs that their radius passes the half width by at most a quarter cell.
  const double span = std::sqrt(0.5 * res * hw + 0.0625 * res * res);
  cover_k_ = std::clamp(static_cast<int>(std::ceil(hl / span)), 1, 8);
  cover_step_ = 2.0 * hl / cover_k_;
  cover_first_ = -hl + 0.5 * cover_step_;
  cover_rho_ = static_cast<float>(std::hypot(0.5 * cover_step_, hw));
  reach_ = std::hypot(hl, hw);
  cover_margin_ = 2.0 * res;
  cover_res_ = res;
}

float DwaPlanner::clearance(double x, double y, double yaw, const Costmap& map) const {
  if (cover_res_ != map.resolution()) return -1.0F;  // no cover yet for this map
  // Cells outside the window are not in the distance field: near its edge, no bound.
  if (!map.contains(map.cell_x(x - reach_), map.cell_y(y - reach_)) ||
      !map.contains(map.cell_x(x + reach_), map.cell_y(y + reach_))) {
    return -1.0F;
  }
  const double c = std::cos(yaw), s = std::sin(yaw);
  double least = 1e9;
  for (int i = 0; i < cover_k_; ++i) {
    const double a = cover_first_ + cover_step_ * i;
    const double px = x + c * a, py = y + s * a;
    const int gx = map.cell_x(px), gy = map.cell_y(py);
    // The field holds distances between cell centres; the distance is 1-Lipschitz, so the
    // disc centre's own distance is at least its cell's less the way to that cell's centre.
    const double off = std::hypot(px - map.world_x(gx), py - map.world_y(gy));
    least = std::min(least, static_cast<double>(map.distance(gx, gy)) - off);
  }
  return static_cast<float>(least - cover_rho_);
}

float DwaPlanner::footprint_clearance(const core::Pose2& pose, const Costmap& map) const {
  const HalfSizes grown = grown_half_sizes(map.resolution());
  const double hl = grown.length, hw = grown.width;
  const double margin = cover_margin_;
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  const double ex = std::fabs(c) * hl + std::fabs(s) * hw + margin;
  const double ey = std::fabs(s) * hl + std::fabs(c) * hw + margin;
  const int x0 = map.cell_x(pose.x - ex), x1 = map.cell_x(pose.x + ex);
  const int y0 = map.cell_y(pose.y - ey), y1 = map.cell_y(pose.y + ey);
  if (!map.contains(x0, y0) || !map.contains(x1, y1)) {
    return footprint_collides(pose, map) ? -1.0F : 0.0F;  // the window's edge: no clearance
  }
  const std::uint8_t* cost = map.costs();
  double least2 = margin * margin;
  bool hit = false;  // a lethal centre inside: collision
  for (int gy = y0; gy <= y1 && !hit; ++gy) {
    const double dy = map.world_y(gy) - pose.y;
    map.for_row_runs(gy, x0, x1 + 1, [&](std::size_t i0, int gx0, int n) {
      for (int k = 0; k < n && !hit; ++k) {
        if (cost[i0 + static_cast<std::size_t>(k)] != kCostLethal) continue;
        const double dx = map.world_x(gx0 + k) - pose.x;
        const double qx = std::max(0.0, std::fabs(c * dx + s * dy) - hl);
        const double qy = std::max(0.0, std::fabs(-s * dx + c * dy) - hw);
        const double d2 = qx * qx + qy * qy;
        hit = d2 <= 0.0;
        least2 = std::min(least2, d2);
      }
    });
  }
  if (hit) return -1.0F;
  return static_cast<float>(std::sqrt(least2));
}

bool DwaPlanner::pose_free(double x, double y, double yaw, float d, const Costmap& map,
                           float& c) const {
  if (d >= r_circ_ + map.resolution()) {
    // The grown footprint's circumscribed disc, less the lookup's half-cell diagonal.
    c = cover_res_ == map.resolution()
            ? std::max(-1.0F, static_cast<float>(d - reach_ - kHalfCellDiagonal * map.resolution()))
            : -1.0F;
    return true;
  }
  c = -1.0F;
  if (d < r_in_) return false;
  c = clearance(x, y, yaw, map);
  if (c >= 0.0F) return true;
  c = footprint_clearance({x, y, yaw}, map);
  return c > 0.0F;
}

core::Pose2 DwaPlanner::Arc::at(double t) const {
  const double yaw = yaw0 + w * t;
  if (std::fabs(w) < 1e-6) {
    return {x0 + v * t * std::cos(yaw0), y0 + v * t * std::sin(yaw0), yaw};
  }
  const double r = v / w;
  return {x0 + r * (std::sin(yaw) - std::sin(yaw0)), y0 - r * (std::cos(yaw) - std::cos(yaw0)),
          yaw};
}

// The robot anywhere between two poses of one arc is free when the free discs around them
// (the centre distance minus the circumscribed radius) cover the arc length between them, or
// when their footprint clearances cover the farthest any footprint point moves between them;
// otherwise the middle is checked and both halves again, down to `depth` splits.
bool DwaPlanner::gap_free(const Arc& arc, const Probe& a, const Probe& b, const Costmap& map,
                          int depth, std::uint32_t& lookups) const {
  const double dt = b.t - a.t;
  const double length = std::fabs(arc.v) * dt;
  if (length <= (a.d - r_circ_) + (b.d - r_circ_)) return true;
  if (a.c >= 0.0F && b.c >= 0.0F &&
      (std::fabs(arc.v) + std::fabs(arc.w) * reach_) * dt <= static_cast<double>(a.c + b.c)) {
    return true;
  }
  Probe m{0.5 * (a.t + b.t), 0.0F, 0.0F};
  const core::Pose2 pm = arc.at(m.t);
  m.d = map.distance_at(pm.x, pm.y);
  ++lookups;
  if (!pose_free(pm.x, pm.y, pm.yaw, m.d, map, m.c)) return false;
  if (depth == 0) return true;  // poses 1/2^depth of a step apart all checked
  return gap_free(arc, a, m, map, depth - 1, lookups) &&
         gap_free(arc, m, b, map, depth - 1, lookups);
}

bool DwaPlanner::segment_free(const core::Pose2& pose, double distance, const Costmap& map) const {
  const Arc arc{pose.x, pose.y, pose.yaw, distance, 0.0};
  Probe a{0.0, map.distance_at(pose.x, pose.y), -1.0F};
  a.c = a.d >= r_in_ ? clearance(pose.x, pose.y, pose.yaw, map) : -1.0F;
  const core::Pose2 e = arc.at(1.0);
  Probe b{1.0, map.distance_at(e.x, e.y), -1.0F};
  std::uint32_t lookups = 0;
  return pose_free(e.x, e.y, e.yaw, b.d, map, b.c) && gap_free(arc, a, b, map, 8, lookups);
}

void DwaPlanner::build_field(const core::Pose2& pose, const Costmap& map) {
  const int n = p_.field_cells;
  res_ = map.resolution();
  fx0_ = map.cell_x(pose.x) - n / 2;
  fy0_ = map.cell_y(pose.y) - n / 2;
  for (Field& f : std::span<Field>(field_.data(), field_.size())) f = {kNoPath, 0};
  const double end = cum_[nearest_] + p_.lookahead;
  for (std::size_t i = nearest_; i < path_.size() && cum_[i] <= end; ++i) {
    const int x = map.cell_x(path_[i].x) - fx0_, y = map.cell_y(path_[i].y) - fy0_;
    if (x < 0 || y < 0 || x >= n || y >= n) continue;
    Field& f = field_[static_cast<std::size_t>(y) * static_cast<std::size_t>(n) +
                      static_cast<std::size_t>(x)];
    f = {0.0F, static_cast<std::uint32_t>(i)};
  }
  // Two-pass chamfer (1, sqrt 2), carrying the nearest seed's path index.
  constexpr float kD = 1.41421356F;
  auto relax = [&](Field& f, int x, int y, float w) {
    if (x < 0 || y < 0 || x >= n || y >= n) return;
    const Field& o = field_[static_cast<std::size_t>(y) * static_cast<std::size_t>(n) +
                            static_cast<std::size_t>(x)];
    if (o.dist + w < f.dist) f = {o.dist + w, o.idx};
  };
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      Field& f = field_[static_cast<std::size_t>(y) * static_cast<std::size_t>(n) +
                        static_cast<std::size_t>(x)];
      relax(f, x - 1, y, 1.0F);
      relax(f, x - 1, y - 1, kD);
      relax(f, x, y - 1, 1.0F);
      relax(f, x + 1, y - 1, kD);
    }
  }
  for (int y = n - 1; y >= 0; --y) {
    for (int x = n - 1; x >= 0; --x) {
      Field& f = field_[static_cast<std::size_t>(y) * static_cast<std::size_t>(n) +
                        static_cast<std::size_t>(x)];
      relax(f, x + 1, y, 1.0F);
      relax(f, x + 1, y + 1, kD);
      relax(f, x, y + 1, 1.0F);
      relax(f, x - 1, y + 1, kD);
    }
  }
}

bool DwaPlanner::field_lookup(const Costmap& map, double x, double y, double& path_dist,
                              double& to_go, std::size_t& index) const {
  const int n = p_.field_cells;
  const int fx = map.cell_x(x) - fx0_, fy = map.cell_y(y) - fy0_;
  if (fx < 0 || fy < 0 || fx >= n || fy >= n) return false;
  const Field& f = field_[static_cast<std::size_t>(fy) * static_cast<std::size_t>(n) +
                          static_cast<std::size_t>(fx)];
  if (f.dist >= kNoPath) return false;
  path_dist = f.dist * res_;
  to_go = cum_.back() - cum_[f.idx];
  index = f.idx;
  return true;
}

// Heading error from `pose` to the path point heading_lookahead beyond path index `from`.
double DwaPlanner::heading_error(const core::Pose2& pose, std::size_t from) const {
  std::size_t ahead = from;
  while (ahead + 1 < path_.size() && cum_[ahead] - cum_[from] < p_.heading_lookahead) ++ahead;
  const double tx = path_[ahead].x - pose.x, ty = path_[ahead].y - pose.y;
  return std::hypot(tx, ty) > 0.05 ? core::wrap_angle(std::atan2(ty, tx) - pose.yaw) : 0.0;
}

void DwaPlanner::update_nearest(const core::Pose2& pose) {
  // Forward along the path within a bounded window, so the index never jumps back to a part
  // of the path that passes close by again.
  double best = 1e18;
  std::size_t best_i = nearest_;
  const double reach = cum_[nearest_] + 2.0;
  for (std::size_t i = nearest_; i < path_.size() && cum_[i] <= reach; ++i) {
    const double d = std::hypot(path_[i].x - pose.x, path_[i].y - pose.y);
    if (d < best) {
      best = d;
      best_i = i;
    }
  }
  nearest_ = best_i;
}

DwaResult DwaPlanner::compute(const core::Pose2& pose, const VelocityCommand& v,
                              const Costmap& map) {
  DwaResult r;
  if (path_.empty()) return r;
  update_nearest(pose);
  const Waypoint& goal = path_.back();
  if (std::hypot(goal.x - pose.x, goal.y - pose.y) < p_.goal_tolerance) {
    r.valid = true;
    r.at_goal = true;
    rotating_ = false;
    return r;
  }
  build_field(pose, map);

  // Oscillation guard: cleared once the robot has moved.
  if (std::hypot(pose.x - guard_pose_.x, pose.y - guard_pose_.y) >= p_.oscillation_reset) {
    blocked_turn_ = 0;
    last_turn_ = 0;
    guard_pose_ = pose;
  }

  // Heading error to a point a little ahead on the path, with hysteresis on turning in place.
  const double err = heading_error(pose, nearest_);
  if (!rotating_ && std::fabs(err) > p_.rotate_enter) {
    rotating_ = true;
    rotate_dir_ = err > 0.0 ? 1 : -1;
    if (rotate_dir_ == blocked_turn_) rotate_dir_ = -rotate_dir_;
  } else if (rotating_ && std::fabs(err) < p_.rotate_exit) {
    rotating_ = false;
  }
  const float d0 = map.distance_at(pose.x, pose.y);
  step_for(d0, r.step, r.angle_step);
  if (cover_res_ != map.resolution()) make_cover(map.resolution());
  const Probe start{0.0, d0, d0 >= r_in_ ? clearance(pose.x, pose.y, pose.yaw, map) : -1.0F};
  const double dt = p_.period;

  if (rotating_) {
    // In place: safe when the circumscribed disc is free, or the footprint is free at every
    // yaw on the way within the next period's sweep.
    const double w_target = rotate_dir_ * std::clamp(2.0 * std::fabs(err), 0.4, p_.max_yaw_rate);
    const double w =
        std::clamp(w_target, v.angular - p_.yaw_accel * dt, v.angular + p_.yaw_accel * dt);
    bool safe = d0 >= r_circ_ + map.resolution();
    if (!safe) {
      safe = true;
      const double sweep = std::max(std::fabs(w) * p_.sim_time * 0.5, 0.2);
      for (double a = 0.0; a <= sweep && safe; a += 0.1) {
        safe = !footprint_collides({pose.x, pose.y, pose.yaw + rotate_dir_ * a}, map);
        ++r.poses;
      }
    }
    if (safe) {
      r.command = {0.0, w};
      r.valid = true;
      r.rotating = true;
      last_turn_ = rotate_dir_;
      return r;
    }
    rotating_ = false;  // boxed in for turning: let the sampler find a way out
  }

  const double v_lo = std::max(0.0, v.linear - p_.accel * dt);
  const double v_hi = std::min(p_.max_speed, v.linear + p_.accel * dt);
  const double w_lo = std::max(-p_.max_yaw_rate, v.angular - p_.yaw_accel * dt);
  const double w_hi = std::min(p_.max_yaw_rate, v.angular + p_.yaw_accel * dt);
  const double horizon = p_.sim_time;
  double best = 1e18;
  VelocityCommand best_cmd{};
  bool found = false;
  const int nw = p_.w_samples + ((w_lo < 0.0 && w_hi > 0.0) ? 1 : 0);  // w = 0 sampled too
  for (int i = 0; i < p_.v_samples; ++i) {
    const double vs = v_lo + (v_hi - v_lo) * i / (p_.v_samples - 1);
    for (int j = 0; j < nw; ++j) {
      const double ws = j < p_.w_samples ? w_lo + (w_hi - w_lo) * j / (p_.w_samples - 1) : 0.0;
      ++r.samples;
      if (vs < 0.05 && blocked_turn_ != 0 && sign(ws, 0.05) == blocked_turn_) {
        ++r.rejected;
        continue;
      }
      const Arc arc{pose.x, pose.y, pose.yaw, vs, ws};
      float d_min = d0;
      bool ok = true;
      core::Pose2 e = pose;
      if (p_.legacy_steps) {
        // base_local_planner's count (the angular term not scaled by sim_time), and poses
        // checked before each integration step: the end pose is never looked at.
        const int steps = std::max(1, static_cast<int>(std::lround(std::max(
                                          vs * horizon / r.step, std::fabs(ws) / r.angle_step))));
        for (int k = 0; k < steps && ok; ++k) {
          e = arc.at(horizon * k / steps);
          const float d = map.distance_at(e.x, e.y);
          ++r.poses;
          float c = 0.0F;
          ok = pose_free(e.x, e.y, e.yaw, d, map, c);
          d_min = std::min(d_min, d);
        }
      } else {
        const int steps =
            std::max(1, static_cast<int>(std::ceil(std::max(
                            vs * horizon / r.step, std::fabs(ws) * horizon / r.angle_step))));
        Probe prev = start;
        for (int k = 1; k <= steps && ok; ++k) {
          Probe cur{horizon * k / steps, 0.0F, 0.0F};
          e = arc.at(cur.t);
          cur.d = map.distance_at(e.x, e.y);
          ++r.poses;
          ok = pose_free(e.x, e.y, e.yaw, cur.d, map, cur.c) &&
               gap_free(arc, prev, cur, map, 6, r.poses);
          d_min = std::min(d_min, cur.d);
          prev = cur;
        }
      }
      double path_dist = 0.0, to_go = 0.0;
      std::size_t idx = 0;
      if (!ok || !field_lookup(map, e.x, e.y, path_dist, to_go, idx)) {
        ++r.rejected;
        continue;
      }
      const double occ = map.cost_for_distance(std::max(1e-3F, d_min)) / 252.0;
      const double heading = std::fabs(heading_error(e, idx)) / M_PI;
      const double score = p_.path_scale * path_dist + p_.goal_scale * to_go +
                           p_.obstacle_scale * occ + p_.heading_scale * heading;
      if (score < best) {
        best = score;
        best_cmd = {vs, ws};
        found = true;
      }
    }
  }
  if (!found) return r;
  r.valid = true;
  r.command = best_cmd;
  r.score = best;
  // In-place turns that reverse without the robot having moved: refuse going back.
  if (best_cmd.linear < 0.05) {
    const int s = sign(best_cmd.angular, 0.05);
    if (s != 0 && last_turn_ != 0 && s != last_turn_) {
      blocked_turn_ = last_turn_;
      ++oscillation_blocks_;
      guard_pose_ = pose;
    }
    if (s != 0) last_turn_ = s;
  }
  return r;
}

}  // namespace strider::nav
