#include "planning.hpp"

#include <algorithm>
#include <cmath>

namespace strider::app {

void PerceptionOut::publish(const perception::StructureMap& structures, std::uint32_t version) {
  nav::SemanticSnapshot s;
  s.version = version;
  for (std::size_t i = 0; i < structures.stair_count() && s.count < nav::SemanticSnapshot::kMax;
       ++i) {
    const perception::Stairs& st = structures.stairs()[i];
    if (!perception::confirmed(st, camera_confirm_frames)) continue;
    s.items[s.count++] = {static_cast<float>(st.x),     static_cast<float>(st.y),
                          static_cast<float>(st.yaw),   static_cast<float>(st.length),
                          static_cast<float>(st.width), 1};
  }
  for (std::size_t i = 0; i < structures.door_count() && s.count < nav::SemanticSnapshot::kMax;
       ++i) {
    const perception::Door& d = structures.doors()[i];
    // The opening: the door's width along the wall, through the wall's thickness.
    s.items[s.count++] = {static_cast<float>(d.x),
                          static_cast<float>(d.y),
                          static_cast<float>(d.yaw),
                          static_cast<float>(d.width),
                          0.35F,
                          0};
  }
  semantic.store(s);
}

// The local costmap's static and semantic layers follow the global map over its window.
void PlanningTask::sync_local() {
  const nav::CellBox w = local->window();
  for (int gy = w.y0; gy < w.y1; ++gy) {
    for (int gx = w.x0; gx < w.x1; ++gx) {
      const bool in_map = gx >= 0 && gy >= 0 && gx < mapper->nx() && gy < mapper->ny();
      const std::uint8_t t = in_map ? ternary(gx, gy) : perception::kMapUnknown;
      local->set_static(gx, gy, t == perception::kMapOccupied ? nav::kCostLethal : nav::kCostFree);
      local->set_semantic(gx, gy, global->semantic_value(gx, gy));
    }
  }
}

void PlanningTask::run_mapping(core::TimeNs /*now*/) {
  hal::PoseEstimate e;
  if (pose_source->read(e).is_ok()) {
    pose_ = e;
    have_pose_ = true;
  }
  if (!have_pose_) return;
  local->move_to(pose_.pose.x, pose_.pose.y);

  const auto range2 = static_cast<float>(config.obstacle_range * config.obstacle_range);
  const auto trace = static_cast<float>(config.raytrace_range);
  perception::MapSample s;
  std::size_t n = 0;
  while (n < config.max_samples_per_cycle && feed->ring.try_pop(s)) {
    ++n;
    // A sweep the last cycle closed half-way (its producer was still pushing) goes on as a
    // sweep of its own: a cell's evidence counts in the sweep that is open.
    if (s.sweep_start != 0 || !sweep_open_) {
      if (sweep_open_) {
        mapper->end_sweep();
        local->end_sweep();
      }
      mapper->begin_sweep(s.ox, s.oy, s.oz);
      local->begin_sweep();
      sweep_open_ = true;
      if (s.sweep_start != 0) ++sweeps;
    }
    mapper->add({s.x, s.y, s.z, NAN});
    // Local obstacle layer: hits in the height band mark, everything low or far clears.
    if (s.z > config.obstacle_max_height) continue;  // a ray over the robot clears nothing
    const float dx = s.x - s.ox, dy = s.y - s.oy;
    const float d2 = dx * dx + dy * dy;
    const int sx = local->cell_x(s.ox), sy = local->cell_y(s.oy);
    using RayEnd = nav::Costmap::RayEnd;
    if (s.z >= config.obstacle_min_height && d2 <= range2) {
      local->sweep_ray(sx, sy, local->cell_x(s.x), local->cell_y(s.y), RayEnd::kMark);
      continue;
    }
    const float d = std::sqrt(d2);
    const float k = d > trace ? trace / d : 1.0F;
    local->sweep_ray(
        sx, sy, local->cell_x(s.ox + dx * k), local->cell_y(s.oy + dy * k),
        s.z < config.obstacle_min_height && k >= 1.0F ? RayEnd::kClear : RayEnd::kKeep);
  }
  samples += n;
  if (sweep_open_) {
    mapper->end_sweep();
    local->end_sweep();
    sweep_open_ = false;
  }
  const perception::OccupancyMapper::Box b = mapper->compute();
  for (int j = b.y0; j < b.y1; ++j) {
    for (int i = b.x0; i < b.x1; ++i) {
      const std::uint8_t t = ternary(i, j);
      global->set_static(i, j,
                         t == perception::kMapOccupied ? nav::kCostLethal
                         : t == perception::kMapFree   ? nav::kCostFree
                                                       : nav::kCostUnknown);
    }
  }
  const nav::SemanticSnapshot snap = perception->semantic.load();
  if (snap.version != semantic_version_) {
    semantic_version_ = snap.version;
    nav::apply_semantic(snap, config.climbs_stairs, *global);
    ++semantic_updates;
  }
  sync_local();
  if (!global->update().empty()) {
    global_changed_ = true;
    ++global_updates;
  }
  (void)local->update();
}

void PlanningTask::run_navigation(core::TimeNs now) {
  if (!have_pose_) {
    out.store(nav::PlanCommand{{}, now, 1});
    return;
  }
  // Back-pressure: more chunks waiting than the bound slows the robot until the queue drains
  // to half of it.
  const std::uint32_t queued = perception->queued_chunks.load(std::memory_order_relaxed);
  max_queued = std::max(max_queued, queued);
  if (!slowed && queued > config.backpressure_chunks) {
    slowed = true;
    ++backpressure_events;
    if (events != nullptr) events->record(now, EventKind::kSlowedDown, "", queued);
  } else if (slowed && queued <= config.backpressure_chunks / 2) {
    slowed = false;
    if (events != nullptr) events->record(now, EventKind::kSpeedRestored);
  }
  if (slowed && last_run_ >= 0) backpressure_time += now - last_run_;
  const bool doubt = pose_in_doubt != nullptr && pose_in_doubt->load(std::memory_order_relaxed);
  if (doubt != doubted) {
    doubted = doubt;
    doubt_events += doubt ? 1 : 0;
    if (events != nullptr) {
      events->record(now, doubt ? EventKind::kSlowedForCheck : EventKind::kSpeedRestored,
                     "localization");
    }
  }
  if (doubted && last_run_ >= 0) doubt_time += now - last_run_;
  last_run_ = now;

  // The operator's requests: a goal joins the queue, a cancel ends every goal.
  GoalRequest rq;
  while (requests != nullptr && requests->try_pop(rq)) {
    if (rq.cancel != 0) {
      const std::size_t n = navigator->cancel(now);
      if (events != nullptr) events->record(now, EventKind::kGoalsCancelled, "", n);
    } else if (!navigator->add_goal(rq.x, rq.y, rq.yaw)) {
      ++goals_refused;
      if (events != nullptr) events->record(now, EventKind::kGoalRefused, "goal list full");
    } else if (events != nullptr) {
      events->record(now, EventKind::kGoalAdded, "", navigator->goal_count() - 1);
    }
  }
  const std::uint64_t recoveries_before = navigator->recoveries();
  const nav::NavOutput o =
      navigator->update(now, pose_.pose, velocity->load(), *local, global_changed_,
                        slowed || doubted ? config.backpressure_speed : 1.0, cpu_clock);
  global_changed_ = false;
  if (events != nullptr && navigator->recoveries() != recoveries_before) {
    events->record(now, EventKind::kRecovery, nav::recovery_name(navigator->recovery_kind()));
  }
  for (std::size_t i = goals_settled.load(std::memory_order_relaxed); i < navigator->goal_count();
       ++i) {
    const nav::GoalRecord& g = navigator->goal(i);
    if (g.outcome == nav::GoalOutcome::kReached) {
      if (events != nullptr) events->record(now, EventKind::kGoalReached, "", i);
    } else if (g.outcome == nav::GoalOutcome::kInfeasible) {
      if (events != nullptr) events->record(now, EventKind::kGoalInfeasible, g.reason, i);
    } else if (g.outcome != nav::GoalOutcome::kCancelled) {
      break;
    }
    goals_settled.store(i + 1, std::memory_order_relaxed);
  }
  GoalStatus gs;
  gs.total = static_cast<std::uint32_t>(navigator->goal_count());
  gs.settled = static_cast<std::uint32_t>(goals_settled.load(std::memory_order_relaxed));
  gs.refused = goals_refused;
  gs.current = static_cast<std::uint32_t>(navigator->current());
  gs.active = navigator->done() ? 0 : 1;
  if (!navigator->done()) {
    const nav::GoalRecord& g = navigator->goal(navigator->current());
    gs.x = g.x;
    gs.y = g.y;
    // The share of the goal done along its plan, never going back within one goal (a replan
    // around a new obstacle lengthens the path; the line should not count down).
    if (share_goal_ != navigator->current()) {
      share_goal_ = navigator->current();
      goal_share_ = 0.0;
    }
    if (g.planned_length > 0.0 && navigator->dwa().has_path()) {
      const double left = navigator->dwa().remaining();
      goal_share_ = std::max(goal_share_, std::clamp(1.0 - left / g.planned_length, 0.0, 1.0));
    }
    gs.share = goal_share_;
  }
  goal_out.store(gs);
  out.store(
      nav::PlanCommand{o.command, now, static_cast<std::uint8_t>(o.stop || !o.active ? 1 : 0)});
  done.store(navigator->done(), std::memory_order_release);
}

}  // namespace strider::app
