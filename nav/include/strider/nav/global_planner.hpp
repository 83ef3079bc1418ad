#pragma once
// Cost-aware grid search on a costmap: A* with an octile heuristic, or Dijkstra (heuristic 0,
// the NavFn wavefront's costs). A step into a cell costs its length in cells times
// neutral_cost + cost_factor * cost, NavFn's weighting. Cells at or above the inscribed cost
// are impassable; unknown cells only with allow_unknown (at unknown_cost). The start is cleared
// over the whole footprint (a robot standing in inflation must be able to leave it), and the
// search has a time budget: past it the plan fails with kTimeout instead of stalling the loop.
// All search state is preallocated for the costmap's window; stamps avoid clearing per plan.
// Costs are counted in integer units (a neutral straight step is 100), so the open list can be
// a bucket ring: A* stays exact for the integer costs, with O(1) queue operations.
#include <cstddef>
#include <cstdint>
#include <limits>

#include "strider/core/arena.hpp"
#include "strider/core/fixed_vector.hpp"
#include "strider/core/time.hpp"
#include "strider/hal/clock.hpp"
#include "strider/nav/costmap.hpp"
#include "strider/nav/route_follower.hpp"

namespace strider::nav {

struct PlannerParams {
  bool use_astar = true;  // false: Dijkstra
  bool allow_unknown = true;
  double neutral_cost = 50.0;
  double cost_factor = 0.8;
  std::uint8_t unknown_cost = 120;  // the cost an unknown cell counts as when allowed
  double footprint_radius = 0.40;   // m: cleared around the start
  double time_budget_s = 0.2;       // host time; 0: unbounded
  std::size_t max_path = 20000;     // waypoints
};

enum class PlanStatus : std::uint8_t {
  kOk,
  kStartOutside,
  kGoalOutside,
  kGoalBlocked,  // the goal cell is lethal or inscribed
  kGoalUnknown,  // unknown and allow_unknown is off
  kNoPath,       // the reachable region is exhausted
  kTimeout,      // the time budget ran out
  kPathTooLong,  // the path does not fit max_path
};
[[nodiscard]] const char* plan_status_name(PlanStatus s);

class GlobalPlanner {
 public:
  [[nodiscard]] bool init(core::Arena& arena, const Costmap& map, const PlannerParams& p);
  // Plans from (sx, sy) to (gx, gy) on the map given at init. `clock` (host time) enforces the
  // budget; nullptr leaves it unbounded.
  [[nodiscard]] PlanStatus plan(double sx, double sy, double gx, double gy,
                                const hal::Clock* clock);

  // The last path found (a failed plan leaves the previous one).
  [[nodiscard]] const core::FixedVector<Waypoint>& path() const { return path_; }
  [[nodiscard]] double path_length() const { return length_; }
  [[nodiscard]] double path_cost() const { return cost_; }  // in neutral straight steps
  [[nodiscard]] std::size_t expansions() const { return expansions_; }
  // Whether any cell of the current path from waypoint `from` on became impassable (cells
  // within the footprint radius of the robot at (rx, ry) excepted, as at the start).
  [[nodiscard]] bool path_blocked(std::size_t from, double rx, double ry) const;
  [[nodiscard]] PlannerParams& params() { return p_; }

 private:
  [[nodiscard]] bool passable(std::uint8_t c) const {
    return c < kCostInscribed || (c == kCostUnknown && p_.allow_unknown);
  }
  [[nodiscard]] float step_cost(std::uint8_t c) const {
    const double v = c == kCostUnknown ? p_.unknown_cost : c;
    return static_cast<float>(p_.neutral_cost + p_.cost_factor * v);
  }
  // Search state of one cell, together so that relaxing a neighbour touches one cache line.
  // Costs are integers (the step cost scaled so a neutral step is 100 units): the open list is
  // a ring of buckets by f, each a doubly linked list through the nodes, so push, pop and
  // decrease-key are O(1); within a bucket the newest node comes first (deeper nodes win ties).
  struct Node {
    std::int32_t g;
    std::int32_t f;
    std::uint32_t parent;
    std::uint32_t prev, next;  // bucket list links (kNone at the ends)
    std::uint32_t stamp;       // generation << 2 | state (1 open, 2 closed)
  };
  void bucket_insert(std::uint32_t cell);
  void bucket_remove(std::uint32_t cell);

  const Costmap* map_ = nullptr;
  PlannerParams p_{};
  std::size_t n_ = 0;
  core::FixedVector<Node> nodes_;
  core::FixedVector<std::uint32_t> buckets_;  // head cell per f mod ring size
  std::uint32_t ring_mask_ = 0;
  std::size_t open_count_ = 0;
  core::FixedVector<Waypoint> path_;
  std::uint32_t generation_ = 0;
  std::size_t expansions_ = 0;
  double length_ = 0.0, cost_ = 0.0;
};

}  // namespace strider::nav
