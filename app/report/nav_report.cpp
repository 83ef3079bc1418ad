#include "nav_report.hpp"

#include "sim_backend.hpp"

#include <cmath>

namespace strider::app {

TruthGrid truth_grid(const hal::sim::SimWorld& world, const Runtime::Parts& p, double height) {
  const perception::OccupancyMapper& m = p.mapper;
  const perception::OccupancyParams& mp = m.params();
  TruthGrid t;
  t.nx = m.nx();
  t.ny = m.ny();
  const std::size_t n = static_cast<std::size_t>(t.nx) * static_cast<std::size_t>(t.ny);
  t.occupied.assign(n, 0);
  t.inside.assign(n, 0);
  const double h = 0.5 * mp.resolution;
  for (int j = 0; j < t.ny; ++j) {
    for (int i = 0; i < t.nx; ++i) {
      const double x = mp.origin_x + (i + 0.5) * mp.resolution;
      const double y = mp.origin_y + (j + 0.5) * mp.resolution;
      const std::size_t k = static_cast<std::size_t>(j) * static_cast<std::size_t>(t.nx) +
                            static_cast<std::size_t>(i);
      t.inside[k] =
          x >= world.min_x() && x <= world.max_x() && y >= world.min_y() && y <= world.max_y();
      t.occupied[k] = world.collides({x, y, 0.0, h, h}, height) ? 1 : 0;
    }
  }
  return t;
}

MapScore score_map(const perception::OccupancyMapper& map, const TruthGrid& t) {
  MapScore s;
  auto k_of = [&](int i, int j) {
    return static_cast<std::size_t>(j) * static_cast<std::size_t>(t.nx) +
           static_cast<std::size_t>(i);
  };
  auto valid = [&](int i, int j) { return i >= 0 && j >= 0 && i < t.nx && j < t.ny; };
  auto truth_occ = [&](int i, int j) { return valid(i, j) && t.occupied[k_of(i, j)] != 0; };
  auto map_occ = [&](int i, int j) {
    return valid(i, j) && map.at(i, j) == perception::kMapOccupied;
  };
  // Within one cell (8-neighbourhood): a surface on a cell boundary is hit on either side.
  auto near = [&](int i, int j, auto&& pred) {
    for (int dj = -1; dj <= 1; ++dj) {
      for (int di = -1; di <= 1; ++di) {
        if (pred(i + di, j + dj)) return true;
      }
    }
    return false;
  };
  std::uint64_t observable_mapped = 0, right = 0, tp = 0, fp = 0, fn = 0;
  constexpr std::pair<int, int> kFour[] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  for (int j = 0; j < t.ny; ++j) {
    for (int i = 0; i < t.nx; ++i) {
      const std::size_t k = k_of(i, j);
      if (t.inside[k] == 0) continue;
      const bool occ = t.occupied[k] != 0;
      const std::uint8_t v = map.at(i, j);
      const bool decided = v != perception::kMapUnknown;
      // Observable truth: free cells, and occupied cells with a free neighbour (a surface; the
      // inside of a wall is never seen). Surfaces facing the mapped area are the IoU's truth.
      bool surface = false, seen_surface = false;
      if (occ) {
        for (auto [di, dj] : kFour) {
          const int x = i + di, y = j + dj;
          if (!valid(x, y) || t.occupied[k_of(x, y)] != 0) continue;
          surface = true;
          seen_surface = seen_surface || map.at(x, y) != perception::kMapUnknown;
        }
      }
      if (!occ || surface) {
        ++s.truth_cells;
        if (decided) ++observable_mapped;
      }
      if (decided) {
        ++s.mapped_cells;
        if ((v == perception::kMapOccupied) == occ) ++right;
      }
      if (seen_surface) (near(i, j, map_occ) ? tp : fn) += 1;
      if (v == perception::kMapOccupied && !near(i, j, truth_occ)) ++fp;
    }
  }
  s.completeness = s.truth_cells > 0 ? static_cast<double>(observable_mapped) / s.truth_cells : 0.0;
  s.accuracy = s.mapped_cells > 0 ? static_cast<double>(right) / s.mapped_cells : 0.0;
  s.occupied_iou =
      tp + fp + fn > 0 ? static_cast<double>(tp) / static_cast<double>(tp + fp + fn) : 0.0;
  return s;
}

std::vector<bool> truth_reachable(const hal::sim::SimWorld& world, const Runtime::Parts& p,
                                  const MissionConfig& config) {
  const TruthGrid t = truth_grid(world, p, config.robot.sim.collision_height);
  core::Arena arena("truth");
  nav::CostmapParams cp = p.global_costmap.params();
  nav::Costmap map;
  nav::GlobalPlanner planner;
  nav::PlannerParams pp;
  pp.allow_unknown = false;
  pp.footprint_radius = 0.0;  // the truth has no inflation to clear at the start
  pp.time_budget_s = 0.0;
  std::vector<bool> out;
  if (!map.init(arena, cp) || !planner.init(arena, map, pp)) return out;
  for (int j = 0; j < t.ny; ++j) {
    for (int i = 0; i < t.nx; ++i) {
      const std::size_t k = static_cast<std::size_t>(j) * static_cast<std::size_t>(t.nx) +
                            static_cast<std::size_t>(i);
      map.set_static(i, j, t.occupied[k] != 0 ? nav::kCostLethal : nav::kCostFree);
    }
  }
  (void)map.update_all();
  const core::Pose2& s = config.world.start;
  for (const auto& g : config.world.goals) {
    out.push_back(planner.plan(s.x, s.y, g[0], g[1], nullptr) == nav::PlanStatus::kOk);
  }
  return out;
}

void write_navigation(JsonWriter& j, const Runtime::Parts& p, const MissionConfig& config) {
  j.begin_object("navigation");
  j.field("mode", p.goals_mode ? "goals" : "route");
  if (!p.goals_mode) {
    j.end_object();
    return;
  }
  const NavigationConfig& nc = config.params.navigation;
  j.field("planner", nc.planner.use_astar ? "astar" : "dijkstra");
  j.field("step_mode", nav::step_mode_name(nc.dwa.mode));
  // Ground truth only where there is a simulator: a real robot's goals and map are unscored.
  const SimBackend* sim = p.backend->sim();
  const std::vector<bool> reachable =
      sim != nullptr ? truth_reachable(sim->world(), p, config) : std::vector<bool>();
  const nav::Navigator& nv = p.navigator;
  j.begin_array("goals");
  for (std::size_t i = 0; i < nv.goal_count(); ++i) {
    const nav::GoalRecord& g = nv.goal(i);
    j.begin_object();
    j.field("x", g.x);
    j.field("y", g.y);
    j.field("outcome", nav::goal_outcome_name(g.outcome));
    if (g.has_yaw) j.field("yaw", g.yaw);
    if (g.outcome != nav::GoalOutcome::kReached) {
      j.field("reason", g.outcome == nav::GoalOutcome::kInfeasible ||
                                g.outcome == nav::GoalOutcome::kCancelled
                            ? g.reason
                            : "mission ended");
    }
    if (sim != nullptr) j.field("truth_reachable", i < reachable.size() && reachable[i]);
    j.field("planned_length_m", g.planned_length);
    j.field("path_length_m", g.driven);
    const core::TimeNs end = g.ended >= 0 ? g.ended : g.started;
    j.field("time_s", g.started >= 0 ? core::to_seconds(end - g.started) : 0.0);
    j.field("plans", g.plans);
    j.field("replans", g.replans);
    j.field("recoveries", g.recoveries);
    j.field("plan_failures", g.plan_failures);
    j.end_object();
  }
  j.end_array();
  j.field("plans", nv.plans());
  j.field("dwa_cycles", nv.dwa_cycles());
  j.field("oscillation_blocks", nv.dwa().oscillation_blocks());
  const PlanningTask& t = p.planning_task;
  j.field("semantic_updates", t.semantic_updates);
  j.begin_object("backpressure");
  j.field("max_queued_chunks", nc.backpressure_chunks);
  j.field("slowdowns", t.backpressure_events);
  j.field("slowed_s", core::to_seconds(t.backpressure_time));
  j.field("max_queued", t.max_queued);
  j.field("pose_checks", t.doubt_events);
  j.field("pose_check_slowed_s", core::to_seconds(t.doubt_time));
  j.end_object();
  j.begin_object("map");
  const perception::OccupancyMapper& m = p.mapper;
  j.field("file", "occupancy.yaml");
  j.field("prior", config.map_file);
  j.field("prior_cells", t.prior_cells);
  j.field("resolution", m.params().resolution);
  j.field("width", m.nx());
  j.field("height", m.ny());
  j.field("sweeps", m.sweeps());
  j.field("rays", m.rays());
  j.field("duplicate_endpoints", m.duplicates());
  j.field("samples", t.samples);
  j.field("samples_dropped", p.map_feed.dropped.load());
  if (sim != nullptr) {
    const MapScore s = score_map(m, truth_grid(sim->world(), p, m.params().max_height));
    j.field("completeness", s.completeness);
    j.field("accuracy", s.accuracy);
    j.field("occupied_iou", s.occupied_iou);
    j.field("truth_cells", s.truth_cells);
    j.field("mapped_cells", s.mapped_cells);
  }
  j.end_object();
  // The local costmap's obstacle layer: rays traced, and rays to an end cell already traced
  // from the same origin in the same sweep (merged, not traced again).
  j.begin_object("local_costmap");
  j.field("rays", p.local_costmap.sweep_rays_traced());
  j.field("rays_merged", p.local_costmap.sweep_rays_merged());
  j.end_object();
  j.end_object();
}

}  // namespace strider::app
