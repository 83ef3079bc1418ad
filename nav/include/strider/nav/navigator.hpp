#pragma once
// Goal-to-goal navigation: the global plan on the global costmap, the DWA on the local one,
// replanning when the map blocks the path (and periodically, as the map grows), a progress
// check, and recovery behaviours bounded in time and count. When recovery is exhausted, or
// the planner keeps failing, the robot is stopped and the goal reported infeasible with the
// reason; the navigator then goes on to the next goal. It never loops without bound.
#include <cstddef>
#include <cstdint>

#include "strider/core/arena.hpp"
#include "strider/core/fixed_vector.hpp"
#include "strider/core/geometry.hpp"
#include "strider/core/time.hpp"
#include "strider/hal/clock.hpp"
#include "strider/nav/costmap.hpp"
#include "strider/nav/dwa.hpp"
#include "strider/nav/global_planner.hpp"

namespace strider::nav {

enum class RecoveryKind : std::uint8_t { kClearCostmap, kRotate, kBackUp };
[[nodiscard]] const char* recovery_name(RecoveryKind k);

struct RecoveryParams {
  double clear_radius = 2.0;     // m of local obstacle layer forgotten around the robot
  double rotate_angle = 6.283;   // rad turned in place at most
  double rotate_speed = 0.6;     // rad/s
  double rotate_time = 15.0;     // s at most
  double backup_distance = 0.3;  // m
  double backup_speed = 0.15;    // m/s
  double backup_time = 4.0;      // s at most
  double rear_check = 0.15;      // m behind the footprint that must be free to keep backing
};

// One recovery behaviour at a time; step() returns the command and whether it has ended.
class Recovery {
 public:
  struct Step {
    VelocityCommand command{};
    bool done = false;
    bool aborted = false;  // ended early: blocked (rear check, rotation footprint) or timed out
  };
  explicit Recovery(const RecoveryParams& p = {}) : p_(p) {}
  void begin(RecoveryKind kind, const core::Pose2& pose, core::TimeNs now);
  Step step(const core::Pose2& pose, core::TimeNs now, Costmap& local, const DwaPlanner& dwa);
  [[nodiscard]] RecoveryKind kind() const { return kind_; }
  [[nodiscard]] const RecoveryParams& params() const { return p_; }

 private:
  RecoveryParams p_;
  RecoveryKind kind_ = RecoveryKind::kClearCostmap;
  core::Pose2 start_{};
  core::TimeNs started_ = 0;
  double turned_ = 0.0;
  double last_yaw_ = 0.0;
};

enum class GoalOutcome : std::uint8_t { kPending, kActive, kReached, kInfeasible, kCancelled };
[[nodiscard]] const char* goal_outcome_name(GoalOutcome o);

struct GoalRecord {
  double x = 0.0, y = 0.0;
  double yaw = 0.0;  // the heading asked for (recorded; the navigator ends on position)
  bool has_yaw = false;
  GoalOutcome outcome = GoalOutcome::kPending;
  const char* reason = "";      // why it was not reached
  double planned_length = 0.0;  // m, the first plan's
  double driven = 0.0;          // m along the estimated pose
  core::TimeNs started = -1, ended = -1;
  std::uint32_t plans = 0;
  std::uint32_t replans = 0;
  std::uint32_t recoveries = 0;
  std::uint32_t plan_failures = 0;
};

struct NavigatorParams {
  double replan_period = 2.0;           // s between plans while following (the map grows)
  double progress_distance = 0.4;       // m the robot must make within progress_time
  double progress_time = 8.0;           // s
  std::uint32_t max_recoveries = 6;     // per goal
  std::uint32_t max_plan_failures = 5;  // consecutive, one second apart
  double goal_time_limit = 300.0;       // s per goal
  double settle_time = 1.0;             // s stopped after a goal before the next
  RecoveryParams recovery{};
};

struct NavOutput {
  VelocityCommand command{};
  bool active = false;  // a goal is in progress
  bool stop = false;    // hold the robot (between goals, after a failure)
};

class Navigator {
 public:
  [[nodiscard]] bool init(core::Arena& arena, std::size_t max_goals, const NavigatorParams& p,
                          GlobalPlanner& planner, DwaPlanner& dwa);
  [[nodiscard]] bool add_goal(double x, double y);
  // A goal given at run time (the operator's), queued after the others; false when full.
  [[nodiscard]] bool add_goal(double x, double y, double yaw);
  // The operator's cancel: the goal in progress and every queued one end as cancelled, and
  // the robot is held. Returns how many were cancelled.
  std::size_t cancel(core::TimeNs now);
  [[nodiscard]] std::size_t capacity() const { return goals_.capacity(); }

  // One cycle; the planner plans on the global costmap it was bound to at init, the DWA and
  // recovery use `local`. `global_changed`: the global costmap was updated since the last
  // cycle.
  // `speed_scale` in (0, 1]: the perception back-pressure's share of the top speed.
  NavOutput update(core::TimeNs now, const core::Pose2& pose, const VelocityCommand& velocity,
                   Costmap& local, bool global_changed, double speed_scale,
                   const hal::Clock* cpu_clock);

  [[nodiscard]] bool done() const { return current_ >= goals_.size(); }
  [[nodiscard]] std::size_t goal_count() const { return goals_.size(); }
  [[nodiscard]] const GoalRecord& goal(std::size_t i) const { return goals_[i]; }
  [[nodiscard]] std::size_t current() const { return current_; }
  [[nodiscard]] const GlobalPlanner& planner() const { return *planner_; }
  [[nodiscard]] const DwaPlanner& dwa() const { return *dwa_; }
  [[nodiscard]] const DwaResult& last_dwa() const { return last_; }
  [[nodiscard]] bool recovering() const { return state_ == State::kRecover; }
  [[nodiscard]] RecoveryKind recovery_kind() const { return recovery_.kind(); }
  [[nodiscard]] std::uint64_t recoveries() const { return recoveries_; }
  // How many times a plan was made (the latest path is planner().path()).
  [[nodiscard]] std::uint64_t plans() const { return plans_; }
  [[nodiscard]] std::uint64_t dwa_cycles() const { return dwa_cycles_; }

 private:
  enum class State : std::uint8_t { kPlan, kFollow, kRecover, kSettle };
  void finish(core::TimeNs now, GoalOutcome o, const char* reason);
  bool plan(core::TimeNs now, const core::Pose2& pose, const hal::Clock* cpu_clock);
  void start_recovery(core::TimeNs now, const core::Pose2& pose, const char* why);

  NavigatorParams p_{};
  GlobalPlanner* planner_ = nullptr;
  DwaPlanner* dwa_ = nullptr;
  Recovery recovery_;
  core::FixedVector<GoalRecord> goals_;
  std::size_t current_ = 0;
  State state_ = State::kPlan;
  core::TimeNs state_since_ = 0;
  core::TimeNs last_plan_ = -1;
  core::TimeNs next_plan_try_ = -1;
  core::Pose2 progress_pose_{};
  core::TimeNs progress_since_ = -1;
  core::Pose2 last_pose_{};
  bool have_pose_ = false;
  std::uint32_t consecutive_failures_ = 0;
  std::uint32_t recovery_index_ = 0;  // next behaviour in the escalation
  double base_speed_ = 0.5;
  DwaResult last_{};
  std::uint64_t plans_ = 0;
  std::uint64_t dwa_cycles_ = 0;
  std::uint64_t recoveries_ = 0;
};

}  // namespace strider::nav
