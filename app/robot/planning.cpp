#include "planning.hpp"

#include <algorithm>
#include <cmath>

namespace strider::app {

void MapFeed::push(const perception::ScanProjector& projector, const core::Vec3& origin) {
  const auto& pts = projector.points();
  for (std::size_t k = 0; k < pts.size(); ++k) {
    const perception::WorldPoint& w = pts[k];
    const MapSample s{static_cast<float>(origin.x),
                      static_cast<float>(origin.y),
                      static_cast<float>(origin.z),
                      w.x,
                      w.y,
                      w.z,
                      static_cast<std::uint8_t>(k == 0 ? 1 : 0)};
    if (!ring.try_push(s)) {
      dropped.fetch_add(pts.size() - k, std::memory_order_relaxed);
      return;
    }
  }
  pushed.fetch_add(pts.size(), std::memory_order_relaxed);
}

void MapFeed::push_depth(const hal::RgbdFrame& frame, const hal::CameraIntrinsics& in,
                         const core::Pose3& world_from_camera, std::uint32_t stride,
                         float max_range) {
  const core::Vec3 o = world_from_camera.t;
  bool first = true;
  std::uint64_t n = 0;
  for (std::uint32_t v = stride / 2; v < in.height; v += stride) {
    for (std::uint32_t u = stride / 2; u < in.width; u += stride) {
      const std::uint16_t raw = frame.depth[static_cast<std::size_t>(v) * in.width + u];
      if (raw == 0) continue;
      const float z = static_cast<float>(raw) * in.depth_scale;
      if (z > max_range) continue;
      // Optical (x right, y down, z forward) to the camera body (x forward, y left, z up).
      const double xo = (static_cast<float>(u) - in.cx) * z / in.fx;
      const double yo = (static_cast<float>(v) - in.cy) * z / in.fy;
      const core::Vec3 w = world_from_camera.apply({z, -xo, -yo});
      const MapSample s{static_cast<float>(o.x),
                        static_cast<float>(o.y),
                        static_cast<float>(o.z),
                        static_cast<float>(w.x),
                        static_cast<float>(w.y),
                        static_cast<float>(w.z),
                        static_cast<std::uint8_t>(first ? 1 : 0)};
      if (!ring.try_push(s)) {
        dropped.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      first = false;
      ++n;
    }
  }
  pushed.fetch_add(n, std::memory_order_relaxed);
}

void PerceptionOut::publish(const perception::StructureMap& structures, std::uint32_t version) {
  SemanticSnapshot s;
  s.version = version;
  for (std::size_t i = 0; i < structures.stair_count() && s.count < SemanticSnapshot::kMax; ++i) {
    const perception::Stairs& st = structures.stairs()[i];
    if (!perception::confirmed(st, camera_confirm_frames)) continue;
    s.items[s.count++] = {static_cast<float>(st.x),     static_cast<float>(st.y),
                          static_cast<float>(st.yaw),   static_cast<float>(st.length),
                          static_cast<float>(st.width), 1};
  }
  for (std::size_t i = 0; i < structures.door_count() && s.count < SemanticSnapshot::kMax; ++i) {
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

void apply_semantic(const SemanticSnapshot& s, bool climbs_stairs, nav::Costmap& map) {
  map.clear_semantic();
  const double res = map.resolution();
  for (std::size_t k = 0; k < s.count; ++k) {
    const SemanticItem& it = s.items[k];
    if (it.stairs != 0 && climbs_stairs) continue;
    const std::uint8_t v = it.stairs != 0 ? nav::kSemanticLethal : nav::kSemanticPassable;
    // Stairs grow by a margin; a door stays its own opening.
    const double hl = 0.5 * it.length + (it.stairs != 0 ? 0.1 : 0.0);
    const double hw = 0.5 * it.width + (it.stairs != 0 ? 0.1 : 0.0);
    const double c = std::cos(it.yaw), sn = std::sin(it.yaw);
    const double r = std::hypot(hl, hw);
    for (int gy = map.cell_y(it.y - r); gy <= map.cell_y(it.y + r); ++gy) {
      for (int gx = map.cell_x(it.x - r); gx <= map.cell_x(it.x + r); ++gx) {
        const double dx = map.world_x(gx) - it.x, dy = map.world_y(gy) - it.y;
        if (std::fabs(c * dx + sn * dy) <= hl + 0.5 * res &&
            std::fabs(-sn * dx + c * dy) <= hw + 0.5 * res) {
          map.set_semantic(gx, gy, v);
        }
      }
    }
  }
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
  MapSample s;
  std::size_t n = 0;
  while (n < config.max_samples_per_cycle && feed->ring.try_pop(s)) {
    ++n;
    if (s.sweep_start != 0) {
      if (sweep_open_) mapper->end_sweep();
      mapper->begin_sweep(s.ox, s.oy, s.oz);
      sweep_open_ = true;
      ++sweeps;
    }
    mapper->add({s.x, s.y, s.z, NAN});
    // Local obstacle layer: hits in the height band mark, everything low or far clears.
    if (s.z > config.obstacle_max_height) continue;  // a ray over the robot clears nothing
    const float dx = s.x - s.ox, dy = s.y - s.oy;
    const float d2 = dx * dx + dy * dy;
    const int sx = local->cell_x(s.ox), sy = local->cell_y(s.oy);
    if (s.z >= config.obstacle_min_height && d2 <= range2) {
      const int ex = local->cell_x(s.x), ey = local->cell_y(s.y);
      local->clear_ray(sx, sy, ex, ey, false);
      local->mark(ex, ey);
      continue;
    }
    const float d = std::sqrt(d2);
    const float k = d > trace ? trace / d : 1.0F;
    local->clear_ray(sx, sy, local->cell_x(s.ox + dx * k), local->cell_y(s.oy + dy * k),
                     s.z < config.obstacle_min_height && k >= 1.0F);
  }
  samples += n;
  if (sweep_open_) {
    mapper->end_sweep();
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
  const SemanticSnapshot snap = perception->semantic.load();
  if (snap.version != semantic_version_) {
    semantic_version_ = snap.version;
    apply_semantic(snap, config.climbs_stairs, *global);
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
    out.store(PlanCommand{{}, now, 1});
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
                        slowed ? config.backpressure_speed : 1.0, cpu_clock);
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
    gs.x = navigator->goal(navigator->current()).x;
    gs.y = navigator->goal(navigator->current()).y;
  }
  goal_out.store(gs);
  out.store(PlanCommand{o.command, now, static_cast<std::uint8_t>(o.stop || !o.active ? 1 : 0)});
  done.store(navigator->done(), std::memory_order_release);
}

}  // namespace strider::app
