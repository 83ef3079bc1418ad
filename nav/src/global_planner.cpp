#include "strider/nav/global_planner.hpp"

#include <algorithm>
#include <cmath>
#include <span>

namespace strider::nav {

const char* plan_status_name(PlanStatus s) {
  switch (s) {
    case PlanStatus::kOk:
      return "ok";
    case PlanStatus::kStartOutside:
      return "start outside the map";
    case PlanStatus::kGoalOutside:
      return "goal outside the map";
    case PlanStatus::kGoalBlocked:
      return "goal in an obstacle";
    case PlanStatus::kGoalUnknown:
      return "goal in unknown space (allow_unknown is off)";
    case PlanStatus::kNoPath:
      return "no path";
    case PlanStatus::kTimeout:
      return "planning time budget exceeded";
    case PlanStatus::kPathTooLong:
      return "path longer than the path buffer";
  }
  return "?";
}

namespace {
constexpr std::uint32_t kNone = 0xFFFFFFFFU;
constexpr std::uint32_t kOpen = 1, kClosed = 2;
}  // namespace

bool GlobalPlanner::init(core::Arena& arena, const Costmap& map, const PlannerParams& p) {
  if (map.params().rolling || !(p.neutral_cost > 0.0) || p.cost_factor < 0.0) return false;
  map_ = &map;
  p_ = p;
  n_ = static_cast<std::size_t>(map.nx()) * static_cast<std::size_t>(map.ny());
  // Integer step costs: 100 units per neutral straight step, the diagonal at sqrt 2 (rounded
  // up, so the octile heuristic in the same units stays consistent).
  const double unit = 100.0 / p.neutral_cost;
  std::int32_t max_step = 0;
  for (int c = 0; c < 256; ++c) {
    const double v = c == kCostUnknown ? p.unknown_cost : c;
    const double straight = unit * (p.neutral_cost + p.cost_factor * v);
    max_step = std::max(max_step, static_cast<std::int32_t>(std::ceil(1.41421356 * straight)));
  }
  // Keys in the open list span at most one step plus one heuristic change above the minimum.
  std::uint32_t ring = 1;
  while (ring < static_cast<std::uint32_t>(max_step) + 200U) ring <<= 1U;
  if (ring > (1U << 20)) return false;  // cost_factor far too large for the neutral cost
  ring_mask_ = ring - 1;
  if (!nodes_.init(arena, n_) || !nodes_.resize(n_) || !buckets_.init(arena, ring) ||
      !buckets_.resize(ring) || !path_.init(arena, p.max_path)) {
    return false;
  }
  for (Node& nd : std::span<Node>(nodes_.data(), n_)) nd = Node{0, 0, 0, kNone, kNone, 0};
  return true;
}

void GlobalPlanner::bucket_insert(std::uint32_t cell) {
  Node& n = nodes_[cell];
  std::uint32_t& head = buckets_[static_cast<std::uint32_t>(n.f) & ring_mask_];
  n.prev = kNone;
  n.next = head;
  if (head != kNone) nodes_[head].prev = cell;
  head = cell;
  ++open_count_;
}

void GlobalPlanner::bucket_remove(std::uint32_t cell) {
  Node& n = nodes_[cell];
  if (n.prev != kNone) {
    nodes_[n.prev].next = n.next;
  } else {
    buckets_[static_cast<std::uint32_t>(n.f) & ring_mask_] = n.next;
  }
  if (n.next != kNone) nodes_[n.next].prev = n.prev;
  --open_count_;
}

PlanStatus GlobalPlanner::plan(double sx, double sy, double gx, double gy,
                               const hal::Clock* clock) {
  // The previous path stays until a new one is found: a failed replan keeps it.
  expansions_ = 0;
  const Costmap& m = *map_;
  const int nx = m.nx(), ny = m.ny();
  const int ox = m.window_x(), oy = m.window_y();
  const int s_x = m.cell_x(sx) - ox, s_y = m.cell_y(sy) - oy;
  const int g_x = m.cell_x(gx) - ox, g_y = m.cell_y(gy) - oy;
  if (s_x < 0 || s_y < 0 || s_x >= nx || s_y >= ny) return PlanStatus::kStartOutside;
  if (g_x < 0 || g_y < 0 || g_x >= nx || g_y >= ny) return PlanStatus::kGoalOutside;
  const int clear = static_cast<int>(std::ceil(p_.footprint_radius / m.resolution()));
  const int clear2 = clear * clear;
  auto in_start = [&](int x, int y) {
    return (x - s_x) * (x - s_x) + (y - s_y) * (y - s_y) <= clear2;
  };
  const std::uint8_t* cost = m.costs();  // row-major over the window (a fixed map)
  const auto id = [nx](int x, int y) {
    return static_cast<std::uint32_t>(y) * static_cast<std::uint32_t>(nx) +
           static_cast<std::uint32_t>(x);
  };
  const std::uint8_t goal_cost = cost[id(g_x, g_y)];
  if (!in_start(g_x, g_y)) {
    if (goal_cost == kCostUnknown && !p_.allow_unknown) return PlanStatus::kGoalUnknown;
    if (!passable(goal_cost)) return PlanStatus::kGoalBlocked;
  }
  // Integer step costs by cell cost for this plan (allow_unknown may have changed).
  const double unit = 100.0 / p_.neutral_cost;
  std::int32_t straight[256], diagonal[256];
  for (int c = 0; c < 256; ++c) {
    const auto cc = static_cast<std::uint8_t>(c);
    const double v = unit * step_cost(cc);
    straight[c] = passable(cc) ? static_cast<std::int32_t>(std::lround(v)) : -1;
    diagonal[c] = passable(cc) ? static_cast<std::int32_t>(std::ceil(1.41421356 * v)) : -1;
  }
  if (++generation_ >= (1U << 29)) {  // stamps wrapped: start over
    for (Node& nd : std::span<Node>(nodes_.data(), n_)) nd.stamp = 0;
    generation_ = 1;
  }
  const std::uint32_t open = generation_ << 2U | kOpen, closed = generation_ << 2U | kClosed;
  std::fill(buckets_.data(), buckets_.data() + buckets_.size(), kNone);
  open_count_ = 0;
  // Octile distance in the same units, from the cheapest straight and diagonal steps.
  const std::int32_t hs = p_.use_astar ? straight[kCostFree] : 0;
  const std::int32_t hd = p_.use_astar ? diagonal[kCostFree] : 0;
  auto heuristic = [&](int x, int y) {
    const int dx = std::abs(x - g_x), dy = std::abs(y - g_y);
    const int lo = std::min(dx, dy), hi = std::max(dx, dy);
    return hs * (hi - lo) + hd * lo;
  };
  Node* nd = nodes_.data();
  const std::uint32_t start = id(s_x, s_y), goal = id(g_x, g_y);
  nd[start] = Node{0, heuristic(s_x, s_y), start, kNone, kNone, open};
  bucket_insert(start);
  std::int32_t current = nd[start].f;

  constexpr int kDx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
  constexpr int kDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  const core::TimeNs deadline = clock != nullptr && p_.time_budget_s > 0.0
                                    ? clock->now() + core::from_seconds(p_.time_budget_s)
                                    : -1;
  bool found = false;
  while (open_count_ > 0) {
    std::uint32_t c = kNone;
    while ((c = buckets_[static_cast<std::uint32_t>(current) & ring_mask_]) == kNone) ++current;
    bucket_remove(c);
    if (c == goal) {
      found = true;
      break;
    }
    nd[c].stamp = closed;
    if ((++expansions_ & 4095U) == 0 && deadline >= 0 && clock->now() > deadline) {
      return PlanStatus::kTimeout;
    }
    const int cx = static_cast<int>(c % static_cast<std::uint32_t>(nx));
    const int cy = static_cast<int>(c / static_cast<std::uint32_t>(nx));
    const std::int32_t gc = nd[c].g;
    const bool edge = cx == 0 || cy == 0 || cx == nx - 1 || cy == ny - 1;
    const bool near_start = std::abs(cx - s_x) <= clear + 1 && std::abs(cy - s_y) <= clear + 1;
    for (int k = 0; k < 8; ++k) {
      const int x = cx + kDx[k], y = cy + kDy[k];
      if (edge && (x < 0 || y < 0 || x >= nx || y >= ny)) continue;
      const std::uint32_t n = id(x, y);
      Node& nn = nd[n];
      if (nn.stamp == closed) continue;
      const std::uint8_t cc = near_start && in_start(x, y) ? kCostFree : cost[n];
      const std::int32_t sc = k < 4 ? straight[cc] : diagonal[cc];
      if (sc < 0) continue;
      const std::int32_t g = gc + sc;
      if (nn.stamp == open) {
        if (g >= nn.g) continue;
        bucket_remove(n);
        nn.f -= nn.g - g;
      } else {
        nn.stamp = open;
        nn.f = g + heuristic(x, y);
      }
      nn.g = g;
      nn.parent = c;
      bucket_insert(n);
    }
  }
  if (!found) return PlanStatus::kNoPath;

  // Walk back from the goal, then reverse into start-to-goal order.
  path_.clear();
  length_ = 0.0;
  for (std::uint32_t c = goal;; c = nd[c].parent) {
    const int x = static_cast<int>(c % static_cast<std::uint32_t>(nx));
    const int y = static_cast<int>(c / static_cast<std::uint32_t>(nx));
    if (!path_.push_back({m.world_x(x + ox), m.world_y(y + oy)})) {
      path_.clear();
      return PlanStatus::kPathTooLong;
    }
    if (c == start) break;
  }
  std::reverse(path_.data(), path_.data() + path_.size());
  // The exact start and goal replace their cells' centres.
  path_[0] = {sx, sy};
  path_.back() = {gx, gy};
  for (std::size_t i = 1; i < path_.size(); ++i) {
    length_ += std::hypot(path_[i].x - path_[i - 1].x, path_[i].y - path_[i - 1].y);
  }
  cost_ = static_cast<double>(nd[goal].g) / 100.0;
  return PlanStatus::kOk;
}

bool GlobalPlanner::path_blocked(std::size_t from, double rx, double ry) const {
  const double r2 = p_.footprint_radius * p_.footprint_radius;
  for (std::size_t i = from; i < path_.size(); ++i) {
    const Waypoint& w = path_[i];
    const double dx = w.x - rx, dy = w.y - ry;
    if (dx * dx + dy * dy <= r2) continue;
    if (!passable(map_->cost_at(w.x, w.y))) return true;
  }
  return false;
}

}  // namespace strider::nav
