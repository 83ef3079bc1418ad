#pragma once
// Dynamic Window Approach local planner with an adaptive simulation step.
//
// Each cycle: the window of velocities reachable within one control period under the
// acceleration limits, sampled v x w; each sample simulated forward for sim_time as a
// constant-velocity arc, in n = ceil(max(v T / ds, |w| T / dtheta)) steps with the end pose
// always among the evaluated poses. Every evaluated pose reads the costmap's distance field
// once: below the inscribed radius it collides, below the circumscribed radius the exact
// footprint is checked, and between two poses farther apart than the free discs around them
// cover, the gap is subdivided, so no step size can tunnel through a thin obstacle.
//
// The step (ds, dtheta) follows the distance to the nearest obstacle at the robot: fine near
// obstacles, coarse in the open. kContinuous interpolates between the two with
// ds = clamp(d - r_inscribed, fine, coarse); kHybrid is the multi-terrain thesis' binary switch
// at switch_distance; kFine and kCoarse fix it, for comparison.
//
// Scores (lower is better), all at the end pose except the obstacle term: distance to the
// global path and path length still to go, both read from one field lookup (a chamfer field
// seeded on the path ahead, carrying the nearest path index), the heading error at the end
// against the path a little ahead of it (which also ranks turns in place), and the worst
// inflation cost along the trajectory. A large heading error to the path turns the robot in place,
// with hysteresis between rotate_enter and rotate_exit; a rotation that flips sign without the
// robot having moved is refused until it has moved (the oscillation guard).
#include <cstddef>
#include <cstdint>

#include "strider/core/arena.hpp"
#include "strider/core/fixed_vector.hpp"
#include "strider/core/geometry.hpp"
#include "strider/nav/command_limiter.hpp"
#include "strider/nav/costmap.hpp"
#include "strider/nav/route_follower.hpp"

namespace strider::nav {

enum class StepMode : std::uint8_t { kFine, kCoarse, kHybrid, kContinuous };
[[nodiscard]] const char* step_mode_name(StepMode m);
[[nodiscard]] bool parse_step_mode(const char* text, StepMode& out);

struct DwaParams {
  double sim_time = 1.7;  // s
  int v_samples = 20;
  int w_samples = 20;
  double period = 0.1;        // s between cycles: the window's reach
  double max_speed = 0.5;     // m/s
  double max_yaw_rate = 1.0;  // rad/s
  double accel = 0.8;         // m/s^2
  double yaw_accel = 3.0;     // rad/s^2
  StepMode mode = StepMode::kContinuous;
  double fine_step = 0.25, fine_angle = 0.2;  // m, rad
  double coarse_step = 0.85, coarse_angle = 0.75;
  double switch_distance = 1.5;                   // m, kHybrid's switch
  double half_length = 0.315, half_width = 0.25;  // footprint rectangle, m
  double path_scale = 6.0;                        // per m off the path
  double goal_scale = 4.0;                        // per m of path still to go
  double obstacle_scale = 1.0;                    // per unit of inflation cost (252 = 1)
  double heading_scale = 0.5;      // per pi rad between the end heading and the path ahead
  double lookahead = 3.0;          // m of path ahead that seeds the field
  double heading_lookahead = 0.6;  // m ahead on the path for the heading error
  double rotate_enter = 1.0, rotate_exit = 0.35;  // rad of heading error
  double oscillation_reset = 0.25;                // m the robot must move to clear the guard
  double goal_tolerance = 0.2;                    // m
  // For comparison only (the experiment in docs/navigation.md): the step count and pose
  // sequence of ROS base_local_planner, which never evaluates the end pose and, at coarse
  // steps, judges a whole trajectory at the current pose.
  bool legacy_steps = false;
  int field_cells = 160;  // side of the path field window
  std::size_t max_path = 20000;
};

struct DwaResult {
  VelocityCommand command{};
  bool valid = false;  // a collision-free trajectory was found (or rotating in place)
  bool at_goal = false;
  bool rotating = false;
  double step = 0.0;  // the step used this cycle, m
  double angle_step = 0.0;
  double score = 0.0;
  std::uint32_t samples = 0;
  std::uint32_t poses = 0;     // pose lookups this cycle
  std::uint32_t rejected = 0;  // samples refused for collision
};

class DwaPlanner {
 public:
  [[nodiscard]] bool init(core::Arena& arena, const DwaParams& p);
  // A new global path (start to goal); resets the progress bookkeeping.
  [[nodiscard]] bool set_path(const Waypoint* points, std::size_t n);
  void clear_path() { path_.clear(); }
  [[nodiscard]] bool has_path() const { return !path_.empty(); }
  // One cycle at `pose` with the current velocity `v`.
  DwaResult compute(const core::Pose2& pose, const VelocityCommand& v, const Costmap& map);

  // The exact footprint at `pose` overlaps a lethal cell (or leaves the map window).
  [[nodiscard]] bool footprint_collides(const core::Pose2& pose, const Costmap& map) const;
  // A lower bound of the distance from the footprint at (x, y, yaw), grown as
  // footprint_collides grows it, to the nearest lethal cell centre; negative where none is
  // proved (near the window's edge, or before the first compute on a map of this resolution).
  // Discs along the footprint's length cover it: the least distance at their centres less
  // their radius.
  [[nodiscard]] float clearance(double x, double y, double yaw, const Costmap& map) const;
  // The exact distance from the grown footprint to the nearest lethal cell centre, up to two
  // cells (scanning the cells around it); -1 when one is inside (a collision), 0
  // when free but next to the window's edge.
  [[nodiscard]] float footprint_clearance(const core::Pose2& pose, const Costmap& map) const;
  // Whether the straight move from `pose` by `distance` (negative: backwards) is free.
  [[nodiscard]] bool segment_free(const core::Pose2& pose, double distance,
                                  const Costmap& map) const;
  [[nodiscard]] std::size_t nearest_index() const { return nearest_; }
  [[nodiscard]] double remaining() const;  // m of path from the robot's nearest point
  [[nodiscard]] DwaParams& params() { return p_; }
  [[nodiscard]] const DwaParams& params() const { return p_; }
  [[nodiscard]] std::uint64_t oscillation_blocks() const { return oscillation_blocks_; }

 private:
  struct Field {
    float dist;         // cells to the nearest seeded path cell
    std::uint32_t idx;  // that path point
  };
  void build_field(const core::Pose2& pose, const Costmap& map);
  [[nodiscard]] bool field_lookup(const Costmap& map, double x, double y, double& path_dist,
                                  double& to_go, std::size_t& index) const;
  [[nodiscard]] double heading_error(const core::Pose2& pose, std::size_t from) const;
  void update_nearest(const core::Pose2& pose);
  // `d`: the distance at the pose's centre; `c` gets a lower bound of the footprint's clearance
  // (negative where none was proved).
  [[nodiscard]] bool pose_free(double x, double y, double yaw, float d, const Costmap& map,
                               float& c) const;
  void make_cover(double res);
  // A lethal cell's centre counts when it lies within the footprint grown by half a cell's
  // diagonal (just over sqrt(2) / 2 cells, so a cell touching the corner counts).
  static constexpr double kHalfCellDiagonal = 0.7072;
  struct HalfSizes {
    double length, width;
  };
  [[nodiscard]] HalfSizes grown_half_sizes(double res) const {
    return {p_.half_length + kHalfCellDiagonal * res, p_.half_width + kHalfCellDiagonal * res};
  }
  // A constant-velocity arc from a pose; `speed` is |v| (the arc length rate).
  struct Arc {
    double x0, y0, yaw0, v, w;
    [[nodiscard]] core::Pose2 at(double t) const;
  };
  // The poses of `arc` between t0 and t1 (centre distances d, clearance bounds c) are free.
  struct Probe {
    double t;
    float d, c;
  };
  [[nodiscard]] bool gap_free(const Arc& arc, const Probe& a, const Probe& b, const Costmap& map,
                              int depth, std::uint32_t& lookups) const;
  void step_for(float d0, double& ds, double& dth) const;

  DwaParams p_{};
  double r_in_ = 0.25, r_circ_ = 0.4;
  // The cover (make_cover), for the map resolution it was made for.
  double cover_res_ = 0.0;
  int cover_k_ = 1;
  double cover_first_ = 0.0, cover_step_ = 0.0;  // local x of the first centre, spacing
  double cover_rho_ = 0.0;                       // disc radius
  double reach_ = 0.0;         // farthest point of the grown footprint from its centre
  double cover_margin_ = 0.1;  // m: footprint_clearance looks this far (two cells)
  core::FixedVector<Waypoint> path_;
  core::FixedVector<double> cum_;  // path length at each point
  core::FixedVector<Field> field_;
  int fx0_ = 0, fy0_ = 0;  // lattice cell of the field's corner
  double res_ = 0.05;
  std::size_t nearest_ = 0;
  bool rotating_ = false;
  int last_turn_ = 0;     // sign of the last in-place rotation
  int rotate_dir_ = 0;    // direction held through one rotate-in-place
  int blocked_turn_ = 0;  // sign refused by the oscillation guard
  core::Pose2 guard_pose_{};
  std::uint64_t oscillation_blocks_ = 0;
};

}  // namespace strider::nav
