// Navigation costs on this machine, as medians of repeated runs (host time, one core):
//   plan_ms          A* across a 1000 x 1000 costmap (5 cm, a 50 x 50 m office: rooms, doors,
//                    corridors), corner to corner
//   inflate_local_ms the 200 x 200 rolling local costmap's incremental update after one
//                    1080-beam scan: the layers combined and inflated over the changed region
//                    (the scan's marking and ray clearing are timed apart)
//   inflate_2000_ms  full inflation of a 2000 x 2000 map, 50 % occupied, 2 m radius (the
//                    figure Nav2 publishes: 48.9 ms single-threaded on a 16-core 5 GHz machine)
//   dwa_ms           one DWA cycle, 20 x 20 samples, 1.7 s horizon, continuous step
//   map_scan_ms      ray casting one 1080-point scan into the occupancy counters
// The last line is `nav plan_ms=... inflate_local_ms=... inflate_2000_ms=... dwa_ms=...
// map_scan_ms=...`; the lines before it give the spread and the extra figures.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "strider/core/arena.hpp"
#include "strider/nav/costmap.hpp"
#include "strider/nav/dwa.hpp"
#include "strider/nav/global_planner.hpp"
#include "strider/perception/occupancy_map.hpp"

namespace strider {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

struct Stats {
  double median = 0, min = 0, max = 0;
};
Stats stats(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return {v[v.size() / 2], v.front(), v.back()};
}

// A 50 x 50 m office floor: 5 m rooms in a grid, 0.15 m walls, a 1 m door in each room's
// south and west walls, a 2 m corridor every third row and column, some furniture.
bool office_wall(double x, double y, std::mt19937& rng) {
  (void)rng;
  const double cell = 5.0, t = 0.075;
  const double fx = std::fmod(x, cell), fy = std::fmod(y, cell);
  const int rx = static_cast<int>(x / cell), ry = static_cast<int>(y / cell);
  const bool corridor_x = rx % 3 == 1, corridor_y = ry % 3 == 1;
  const bool wall_x = fx < t || fx > cell - t;  // a vertical wall line
  const bool wall_y = fy < t || fy > cell - t;
  const bool door_x = std::fabs(fy - 2.5) < 0.5;  // door in a vertical wall
  const bool door_y = std::fabs(fx - 2.5) < 0.5;
  if (x < 0.15 || y < 0.15 || x > 49.85 || y > 49.85) return true;
  if (wall_x && !door_x && !corridor_y) return true;
  if (wall_y && !door_y && !corridor_x) return true;
  // A desk in every room that is not a corridor.
  if (!corridor_x && !corridor_y && fx > 3.5 && fx < 4.3 && fy > 3.6 && fy < 4.4) return true;
  return false;
}

double bench_plan(std::vector<double>& out) {
  core::Arena arena("plan");
  nav::CostmapParams cp;
  cp.nx = cp.ny = 1000;
  cp.inflation.inscribed_radius = 0.25;
  cp.inflation.inflation_radius = 0.7;
  cp.inflation.cost_scaling_factor = 3.0;
  cp.inflation.distance_cap = 0.7;
  nav::Costmap map;
  if (!map.init(arena, cp)) return -1;
  std::mt19937 rng(3);
  for (int j = 0; j < 1000; ++j) {
    for (int i = 0; i < 1000; ++i) {
      map.set_static(
          i, j,
          office_wall(map.world_x(i), map.world_y(j), rng) ? nav::kCostLethal : nav::kCostFree);
    }
  }
  // The office map's full inflation too: walls and open rooms, where the random map of the
  // inflate_2000 figure is clutter everywhere (the two take different row paths).
  std::vector<double> office_ms;
  for (int rep = 0; rep < 5; ++rep) {
    const auto t0 = Clock::now();
    (void)map.update_all();
    office_ms.push_back(ms_since(t0));
  }
  std::printf(
      "plan: full inflation of the office map median %.2f ms (rows: %llu near, %llu "
      "envelope)\n",
      stats(office_ms).median, static_cast<unsigned long long>(map.rows_near()),
      static_cast<unsigned long long>(map.rows_envelope()));
  nav::GlobalPlanner planner;
  nav::PlannerParams pp;
  pp.time_budget_s = 0.0;
  if (!planner.init(arena, map, pp)) return -1;
  const double pairs[][4] = {{1.2, 1.2, 47.0, 47.0},
                             {47.0, 1.2, 1.2, 47.0},
                             {1.2, 47.0, 47.0, 1.2},
                             {47.0, 47.0, 1.2, 1.2}};
  double length = 0.0;
  std::size_t expansions = 0;
  for (int rep = 0; rep < 5; ++rep) {
    for (const auto& q : pairs) {
      const auto t0 = Clock::now();
      const nav::PlanStatus st = planner.plan(q[0], q[1], q[2], q[3], nullptr);
      if (st != nav::PlanStatus::kOk) {
        std::fprintf(stderr, "plan (%.1f, %.1f) -> (%.1f, %.1f): %s\n", q[0], q[1], q[2], q[3],
                     nav::plan_status_name(st));
        return -1;
      }
      out.push_back(ms_since(t0));
      length = planner.path_length();
      expansions = planner.expansions();
    }
  }
  std::printf("plan: 1000 x 1000 office, corner to corner, path %.1f m, %zu expansions\n", length,
              expansions);
  return 0;
}

// A scan of 1080 beams over 270 degrees from `x, y` against circles and the map's border.
struct Scene {
  std::vector<std::array<double, 3>> discs;
  double range(double x, double y, double a) const {
    double best = 30.0;
    const double c = std::cos(a), s = std::sin(a);
    for (const auto& d : discs) {
      const double dx = d[0] - x, dy = d[1] - y;
      const double along = dx * c + dy * s;
      const double off2 = dx * dx + dy * dy - along * along;
      if (along <= 0 || off2 > d[2] * d[2]) continue;
      best = std::min(best, along - std::sqrt(d[2] * d[2] - off2));
    }
    return best;
  }
};

void bench_local(std::vector<double>& out) {
  core::Arena arena("local");
  nav::CostmapParams cp;
  cp.nx = cp.ny = 200;
  cp.rolling = true;
  cp.unknown_is_free = true;
  cp.inflation.inscribed_radius = 0.25;
  cp.inflation.inflation_radius = 0.7;
  cp.inflation.cost_scaling_factor = 3.0;
  cp.inflation.distance_cap = 1.6;
  nav::Costmap map;
  if (!map.init(arena, cp)) return;
  Scene scene;
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 60; ++k)
    scene.discs.push_back({40 * u(rng), 10 * u(rng), 0.1 + 0.3 * u(rng)});
  std::vector<double> marking;
  for (int step = 0; step < 200; ++step) {
    const double x = 2.0 + 0.05 * step, y = 5.0, yaw = 0.0;
    const auto t0 = Clock::now();
    map.move_to(x, y);
    const int sx = map.cell_x(x), sy = map.cell_y(y);
    for (int b = 0; b < 1080; ++b) {
      const double a = yaw - 0.75 * M_PI + 1.5 * M_PI * b / 1079.0;
      const double r = scene.range(x, y, a);
      const double hx = x + r * std::cos(a), hy = y + r * std::sin(a);
      if (r <= 4.0) {
        map.clear_ray(sx, sy, map.cell_x(hx), map.cell_y(hy), false);
        map.mark(map.cell_x(hx), map.cell_y(hy));
      } else {
        map.clear_ray(sx, sy, map.cell_x(x + 5.0 * std::cos(a)), map.cell_y(y + 5.0 * std::sin(a)),
                      false);
      }
    }
    const double marked = ms_since(t0);
    const auto t1 = Clock::now();
    (void)map.update();
    if (step >= 20) {
      out.push_back(ms_since(t1));
      marking.push_back(marked);
    }
  }
  std::printf(
      "local: marking and ray clearing of the 1080-beam scan median %.3f ms (not in "
      "inflate_local_ms)\n",
      stats(marking).median);
}

double bench_full(std::vector<double>& out) {
  core::Arena arena("full");
  nav::CostmapParams cp;
  cp.nx = cp.ny = 2000;
  cp.inflation.inscribed_radius = 0.25;
  cp.inflation.inflation_radius = 2.0;
  cp.inflation.cost_scaling_factor = 3.0;
  cp.inflation.distance_cap = 2.0;
  nav::Costmap map;
  if (!map.init(arena, cp)) return -1;
  std::mt19937 rng(5);
  std::bernoulli_distribution half(0.5);
  for (int j = 0; j < 2000; ++j) {
    for (int i = 0; i < 2000; ++i)
      map.set_static(i, j, half(rng) ? nav::kCostLethal : nav::kCostFree);
  }
  for (int rep = 0; rep < 5; ++rep) {
    const auto t0 = Clock::now();
    (void)map.update_all();
    out.push_back(ms_since(t0));
  }
  std::printf("full: rows %llu near, %llu envelope\n",
              static_cast<unsigned long long>(map.rows_near()),
              static_cast<unsigned long long>(map.rows_envelope()));
  return 0;
}

void bench_dwa(std::vector<double>& out) {
  core::Arena arena("dwa");
  nav::CostmapParams cp;
  cp.nx = cp.ny = 160;
  cp.rolling = true;
  cp.unknown_is_free = true;
  cp.inflation.inscribed_radius = 0.25;
  cp.inflation.inflation_radius = 0.7;
  cp.inflation.cost_scaling_factor = 3.0;
  cp.inflation.distance_cap = 1.6;
  nav::Costmap map;
  if (!map.init(arena, cp)) return;
  map.move_to(4.0, 4.0);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 25; ++k) {
    const double cx = 8 * u(rng), cy = 8 * u(rng);
    if (std::hypot(cx - 4.0, cy - 4.0) < 1.0) continue;
    map.mark(map.cell_x(cx), map.cell_y(cy));
  }
  (void)map.update_all();
  nav::DwaParams dp;
  dp.max_speed = 0.7;
  nav::DwaPlanner dwa;
  if (!dwa.init(arena, dp)) return;
  std::vector<nav::Waypoint> path;
  for (int k = 0; k <= 160; ++k) path.push_back({4.0 + 0.025 * k, 4.0 + 0.01 * k});
  if (!dwa.set_path(path.data(), path.size())) return;
  std::uint32_t poses = 0;
  for (int rep = 0; rep < 300; ++rep) {
    const auto t0 = Clock::now();
    const nav::DwaResult r = dwa.compute({4.0, 4.0, 0.3}, {0.4, 0.1}, map);
    out.push_back(ms_since(t0));
    poses = r.poses;
  }
  std::printf("dwa: %d x %d samples, %u pose lookups per cycle\n", dp.v_samples, dp.w_samples,
              poses);
}

void bench_map_scan(std::vector<double>& out) {
  core::Arena arena("map");
  perception::OccupancyParams p;
  p.nx = p.ny = 800;
  p.origin_x = p.origin_y = -20.0;
  nav::CostmapParams unused;
  (void)unused;
  perception::OccupancyMapper m;
  if (!m.init(arena, p)) return;
  // An office-like room: walls 4 to 9 m away, a few pillars.
  Scene scene;
  for (int k = 0; k < 8; ++k) scene.discs.push_back({-3.0 + 2.0 * k, 2.5, 0.2});
  std::vector<double> compute_ms;
  for (int rep = 0; rep < 200; ++rep) {
    const double x = 0.01 * rep, y = 0.0;
    std::vector<perception::MapPoint> pts;
    for (int b = 0; b < 1080; ++b) {
      const double a = -0.75 * M_PI + 1.5 * M_PI * b / 1079.0;
      double r = scene.range(x, y, a);
      const double wall = std::min(std::fabs((std::cos(a) > 0 ? 9.0 - x : -6.0 - x) / std::cos(a)),
                                   std::fabs((std::sin(a) > 0 ? 4.0 : -4.0) / std::sin(a)));
      r = std::min(r, wall);
      pts.push_back({static_cast<float>(x + r * std::cos(a)), static_cast<float>(r * std::sin(a)),
                     0.3F, NAN});
    }
    const auto t0 = Clock::now();
    m.begin_sweep(x, y, 0.3);
    for (const auto& q : pts) m.add(q);
    m.end_sweep();
    out.push_back(ms_since(t0));
    const auto t1 = Clock::now();
    (void)m.compute();
    compute_ms.push_back(ms_since(t1));
  }
  const Stats c = stats(compute_ms);
  std::printf(
      "map: ternary update of the scan's region (smoothing, Canny) median %.3f ms, "
      "%llu rays, %llu endpoints merged\n",
      c.median, static_cast<unsigned long long>(m.rays()),
      static_cast<unsigned long long>(m.duplicates()));
}

}  // namespace
}  // namespace strider

int main() {
  using strider::Stats;
  std::vector<double> plan, local, full, dwa, scan;
  if (strider::bench_plan(plan) != 0 || strider::bench_full(full) != 0) {
    std::fprintf(stderr, "bench_nav: set-up failed\n");
    return 1;
  }
  strider::bench_local(local);
  strider::bench_dwa(dwa);
  strider::bench_map_scan(scan);
  const Stats a = strider::stats(plan), b = strider::stats(local), c = strider::stats(full),
              d = strider::stats(dwa), e = strider::stats(scan);
  std::printf(
      "spread (min / median / max ms): plan %.2f/%.2f/%.2f  local %.3f/%.3f/%.3f  "
      "full %.1f/%.1f/%.1f  dwa %.3f/%.3f/%.3f  map %.3f/%.3f/%.3f\n",
      a.min, a.median, a.max, b.min, b.median, b.max, c.min, c.median, c.max, d.min, d.median,
      d.max, e.min, e.median, e.max);
  std::printf(
      "nav plan_ms=%.3f inflate_local_ms=%.3f inflate_2000_ms=%.1f dwa_ms=%.3f "
      "map_scan_ms=%.3f\n",
      a.median, b.median, c.median, d.median, e.median);
  return 0;
}
