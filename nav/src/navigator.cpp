#include "strider/nav/navigator.hpp"

#include <algorithm>
#include <cmath>

namespace strider::nav {

namespace {
constexpr RecoveryKind kEscalation[] = {RecoveryKind::kClearCostmap, RecoveryKind::kRotate,
                                        RecoveryKind::kBackUp};
}  // namespace

const char* recovery_name(RecoveryKind k) {
  switch (k) {
    case RecoveryKind::kClearCostmap:
      return "clear_costmap";
    case RecoveryKind::kRotate:
      return "rotate";
    case RecoveryKind::kBackUp:
      return "back_up";
  }
  return "?";
}

const char* goal_outcome_name(GoalOutcome o) {
  switch (o) {
    case GoalOutcome::kPending:
      return "pending";
    case GoalOutcome::kActive:
      return "active";
    case GoalOutcome::kReached:
      return "reached";
    case GoalOutcome::kInfeasible:
      return "infeasible";
    case GoalOutcome::kCancelled:
      return "cancelled";
  }
  return "?";
}

void Recovery::begin(RecoveryKind kind, const core::Pose2& pose, core::TimeNs now) {
  kind_ = kind;
  start_ = pose;
  started_ = now;
  turned_ = 0.0;
  last_yaw_ = pose.yaw;
}

Recovery::Step Recovery::step(const core::Pose2& pose, core::TimeNs now, Costmap& local,
                              const DwaPlanner& dwa) {
  Step s;
  const double elapsed = core::to_seconds(now - started_);
  switch (kind_) {
    case RecoveryKind::kClearCostmap:
      // The obstacle layer refills from the next scans; what was a ghost does not come back.
      local.clear_obstacles_around(pose.x, pose.y, p_.clear_radius);
      s.done = true;
      return s;
    case RecoveryKind::kRotate:
      turned_ += std::fabs(core::wrap_angle(pose.yaw - last_yaw_));
      last_yaw_ = pose.yaw;
      if (turned_ >= p_.rotate_angle) {
        s.done = true;
      } else if (elapsed > p_.rotate_time ||
                 dwa.footprint_collides({pose.x, pose.y, pose.yaw + 0.15}, local)) {
        s.done = s.aborted = true;
      } else {
        s.command = {0.0, p_.rotate_speed};
      }
      return s;
    case RecoveryKind::kBackUp: {
      const double moved = std::hypot(pose.x - start_.x, pose.y - start_.y);
      if (moved >= p_.backup_distance) {
        s.done = true;
      } else if (elapsed > p_.backup_time || !dwa.segment_free(pose, -p_.rear_check, local)) {
        s.done = s.aborted = true;  // boxed in behind, or not moving: never an endless back-up
      } else {
        s.command = {-p_.backup_speed, 0.0};
      }
      return s;
    }
  }
  s.done = true;
  return s;
}

bool Navigator::init(core::Arena& arena, std::size_t max_goals, const NavigatorParams& p,
                     GlobalPlanner& planner, DwaPlanner& dwa) {
  p_ = p;
  planner_ = &planner;
  dwa_ = &dwa;
  recovery_ = Recovery(p.recovery);
  base_speed_ = dwa.params().max_speed;
  return goals_.init(arena, max_goals);
}

bool Navigator::add_goal(double x, double y) {
  GoalRecord g;
  g.x = x;
  g.y = y;
  return goals_.push_back(g);
}

bool Navigator::add_goal(double x, double y, double yaw) {
  GoalRecord g;
  g.x = x;
  g.y = y;
  g.yaw = yaw;
  g.has_yaw = true;
  return goals_.push_back(g);
}

std::size_t Navigator::cancel(core::TimeNs now) {
  std::size_t n = 0;
  for (std::size_t i = current_; i < goals_.size(); ++i) {
    GoalRecord& g = goals_[i];
    if (g.outcome != GoalOutcome::kPending && g.outcome != GoalOutcome::kActive) continue;
    g.outcome = GoalOutcome::kCancelled;
    g.reason = "cancelled by the operator";
    g.ended = now;
    ++n;
  }
  current_ = goals_.size();
  dwa_->clear_path();
  state_ = State::kPlan;
  return n;
}

void Navigator::finish(core::TimeNs now, GoalOutcome o, const char* reason) {
  GoalRecord& g = goals_[current_];
  g.outcome = o;
  g.reason = reason;
  g.ended = now;
  dwa_->clear_path();
  state_ = State::kSettle;
  state_since_ = now;
}

bool Navigator::plan(core::TimeNs now, const core::Pose2& pose, const hal::Clock* cpu_clock) {
  GoalRecord& g = goals_[current_];
  const PlanStatus st = planner_->plan(pose.x, pose.y, g.x, g.y, cpu_clock);
  ++plans_;
  last_plan_ = now;
  if (st == PlanStatus::kOk) {
    ++g.plans;
    if (g.plans == 1) {
      g.planned_length = planner_->path_length();
    } else {
      ++g.replans;
    }
    const auto& path = planner_->path();
    (void)dwa_->set_path(path.data(), path.size());
    consecutive_failures_ = 0;
    return true;
  }
  ++g.plan_failures;
  ++consecutive_failures_;
  const bool hopeless = st == PlanStatus::kStartOutside || st == PlanStatus::kGoalOutside;
  if (hopeless || consecutive_failures_ >= p_.max_plan_failures) {
    finish(now, GoalOutcome::kInfeasible, plan_status_name(st));
  }
  return false;
}

void Navigator::start_recovery(core::TimeNs now, const core::Pose2& pose, const char* why) {
  GoalRecord& g = goals_[current_];
  if (g.recoveries >= p_.max_recoveries) {
    finish(now, GoalOutcome::kInfeasible, why);
    return;
  }
  ++g.recoveries;
  ++recoveries_;
  recovery_.begin(kEscalation[recovery_index_ % std::size(kEscalation)], pose, now);
  ++recovery_index_;
  state_ = State::kRecover;
  state_since_ = now;
}

NavOutput Navigator::update(core::TimeNs now, const core::Pose2& pose,
                            const VelocityCommand& velocity, Costmap& local, bool global_changed,
                            double speed_scale, const hal::Clock* cpu_clock) {
  NavOutput out;
  if (!have_pose_) {
    last_pose_ = pose;
    have_pose_ = true;
  }
  if (done()) {
    out.stop = true;
    return out;
  }
  GoalRecord& g = goals_[current_];
  if (g.outcome == GoalOutcome::kPending) {
    g.outcome = GoalOutcome::kActive;
    g.started = now;
    state_ = State::kPlan;
    next_plan_try_ = now;
    progress_pose_ = pose;
    progress_since_ = now;
    recovery_index_ = 0;
    consecutive_failures_ = 0;
  }
  if (g.outcome == GoalOutcome::kActive) {
    g.driven += std::hypot(pose.x - last_pose_.x, pose.y - last_pose_.y);
    if (core::to_seconds(now - g.started) > p_.goal_time_limit) {
      finish(now, GoalOutcome::kInfeasible, "goal time limit");
    }
  }
  last_pose_ = pose;
  dwa_->params().max_speed = base_speed_ * std::clamp(speed_scale, 0.1, 1.0);

  if (state_ == State::kSettle) {
    out.stop = true;
    if (core::to_seconds(now - state_since_) >= p_.settle_time) {
      ++current_;
      state_ = State::kPlan;
    }
    return out;
  }
  out.active = true;
  if (state_ == State::kPlan) {
    if (now < next_plan_try_) return out;
    if (!plan(now, pose, cpu_clock)) {
      next_plan_try_ = now + core::kNsPerS;
      return out;
    }
    state_ = State::kFollow;
    progress_pose_ = pose;
    progress_since_ = now;
  }
  if (state_ == State::kRecover) {
    const Recovery::Step s = recovery_.step(pose, now, local, *dwa_);
    out.command = s.command;
    if (s.done) {
      state_ = State::kPlan;
      next_plan_try_ = now;
      progress_pose_ = pose;
      progress_since_ = now;
    }
    return out;
  }

  // Following. Replan when the map blocks the path, and now and then as the map grows.
  const bool blocked =
      global_changed && planner_->path_blocked(dwa_->nearest_index(), pose.x, pose.y);
  if (blocked || core::to_seconds(now - last_plan_) >= p_.replan_period) {
    if (!plan(now, pose, cpu_clock) && blocked) {
      if (state_ != State::kSettle) {
        state_ = State::kPlan;
        next_plan_try_ = now + core::kNsPerS;
      }
      return out;
    }
    if (state_ == State::kSettle) return out;
  }
  last_ = dwa_->compute(pose, velocity, local);
  ++dwa_cycles_;
  if (last_.at_goal) {
    finish(now, GoalOutcome::kReached, "");
    out.stop = true;
    return out;
  }
  if (!last_.valid) {
    start_recovery(now, pose, "no collision-free trajectory; recoveries exhausted");
    return out;
  }
  if (std::hypot(pose.x - progress_pose_.x, pose.y - progress_pose_.y) >= p_.progress_distance) {
    progress_pose_ = pose;
    progress_since_ = now;
    recovery_index_ = 0;  // progress after a recovery: the escalation starts over
  } else if (core::to_seconds(now - progress_since_) > p_.progress_time) {
    start_recovery(now, pose, "no progress; recoveries exhausted");
    return out;
  }
  out.command = last_.command;
  return out;
}

}  // namespace strider::nav
