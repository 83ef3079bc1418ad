// Costmap inflation against brute force, the rolling window, A* against Dijkstra, the DWA's
// collision guarantee and adaptive step, recovery bounds and the navigator's failure paths.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "strider/core/arena.hpp"
#include "strider/nav/costmap.hpp"
#include "strider/nav/dwa.hpp"
#include "strider/nav/global_planner.hpp"
#include "strider/nav/navigator.hpp"

namespace strider::nav {
namespace {

CostmapParams small_params(int n, bool rolling = false) {
  CostmapParams p;
  p.resolution = 0.05;
  p.nx = n;
  p.ny = n;
  p.rolling = rolling;
  p.inflation.inscribed_radius = 0.2;
  p.inflation.inflation_radius = 0.5;
  p.inflation.cost_scaling_factor = 5.0;
  p.inflation.distance_cap = 0.8;
  return p;
}

// Brute force: the cost of (gx, gy) from the exact distance to every lethal cell of the window.
void expect_matches_brute_force(const Costmap& m) {
  std::vector<std::pair<int, int>> lethal;
  const CellBox w = m.window();
  for (int y = w.y0; y < w.y1; ++y) {
    for (int x = w.x0; x < w.x1; ++x) {
      if (m.cost(x, y) == kCostLethal) lethal.emplace_back(x, y);
    }
  }
  int checked = 0;
  for (int y = w.y0; y < w.y1; ++y) {
    for (int x = w.x0; x < w.x1; ++x) {
      if (m.cost(x, y) == kCostLethal) continue;
      double best = 1e9;
      for (auto [lx, ly] : lethal) best = std::min(best, std::hypot(lx - x, ly - y));
      const double d = best * m.resolution();
      const std::uint8_t want = m.cost_for_distance(d);
      const std::uint8_t got = m.cost(x, y);
      if (got == kCostUnknown) continue;
      ASSERT_EQ(got, want) << "cell " << x << "," << y << " d=" << d;
      ASSERT_NEAR(m.distance(x, y), std::min(d, m.params().inflation.distance_cap), 1e-4);
      ++checked;
    }
  }
  EXPECT_GT(checked, 0);
}

TEST(Costmap, CostTableFollowsTheConvention) {
  core::Arena arena("t");
  Costmap m;
  ASSERT_TRUE(m.init(arena, small_params(20)));
  EXPECT_EQ(m.cost_for_distance(0.0), kCostLethal);
  EXPECT_EQ(m.cost_for_distance(0.1), kCostInscribed);
  EXPECT_EQ(m.cost_for_distance(0.2), kCostInscribed);
  EXPECT_EQ(m.cost_for_distance(0.3), static_cast<std::uint8_t>(252 * std::exp(-5.0 * 0.1)));
  EXPECT_EQ(m.cost_for_distance(0.51), kCostFree);
}

TEST(Costmap, InflationMatchesBruteForceAndIncrementalEqualsFull) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 4; ++trial) {
    core::Arena arena("t");
    Costmap m, ref;
    CostmapParams p = small_params(60);
    ASSERT_TRUE(m.init(arena, p));
    ASSERT_TRUE(ref.init(arena, p));
    std::uniform_int_distribution<int> cell(0, 59);
    for (int k = 0; k < 40; ++k) {
      const int x = cell(rng), y = cell(rng);
      m.set_static(x, y, kCostLethal);
      ref.set_static(x, y, kCostLethal);
    }
    for (int y = 0; y < 60; ++y) {
      for (int x = 0; x < 60; ++x) {
        if (m.static_value(x, y) != kCostLethal) {
          m.set_static(x, y, kCostFree);
          ref.set_static(x, y, kCostFree);
        }
      }
    }
    (void)m.update_all();
    expect_matches_brute_force(m);
    // Small changes, updated incrementally, against a full recomputation.
    for (int step = 0; step < 10; ++step) {
      const int x = cell(rng), y = cell(rng);
      const std::uint8_t v = m.static_value(x, y) == kCostLethal ? kCostFree : kCostLethal;
      m.set_static(x, y, v);
      ref.set_static(x, y, v);
      const CellBox written = m.update();
      EXPECT_FALSE(written.empty());
      (void)ref.update_all();
      for (int yy = 0; yy < 60; ++yy) {
        for (int xx = 0; xx < 60; ++xx) {
          ASSERT_EQ(m.cost(xx, yy), ref.cost(xx, yy)) << xx << "," << yy;
        }
      }
    }
  }
}

// From scattered obstacles to a map mostly lethal: the rows the near-source passes finish, the
// rows they give up on and the rows sent to the lower envelope at once, all exact.
TEST(Costmap, InflationIsExactAtEveryClutter) {
  std::mt19937 rng(11);
  std::uint64_t near = 0, envelope = 0;
  for (const double density : {0.02, 0.2, 0.5, 0.7, 0.9}) {
    core::Arena arena("t");
    Costmap m;
    ASSERT_TRUE(m.init(arena, small_params(60)));
    std::bernoulli_distribution lethal(density);
    for (int y = 0; y < 60; ++y) {
      for (int x = 0; x < 60; ++x) m.set_static(x, y, lethal(rng) ? kCostLethal : kCostFree);
    }
    (void)m.update_all();
    SCOPED_TRACE(density);
    expect_matches_brute_force(m);
    near += m.rows_near();
    envelope += m.rows_envelope();
  }
  EXPECT_GT(near, 0U);
  EXPECT_GT(envelope, 0U);
}

TEST(Costmap, UnknownStaysUnknownUnlessInscribed) {
  core::Arena arena("t");
  Costmap m;
  ASSERT_TRUE(m.init(arena, small_params(40)));
  m.set_static(20, 20, kCostLethal);
  (void)m.update();
  EXPECT_EQ(m.cost(20, 20), kCostLethal);
  EXPECT_EQ(m.cost(22, 20), kCostInscribed);  // 0.1 m, unknown but inside the inscribed disc
  EXPECT_EQ(m.cost(30, 20), kCostUnknown);
  m.set_static(30, 20, kCostFree);
  m.set_static(31, 20, kCostFree);
  (void)m.update();
  EXPECT_EQ(m.cost(30, 20), m.cost_for_distance(0.5));  // the inflation radius: still inflated
  EXPECT_EQ(m.cost(31, 20), kCostFree);                 // beyond it
}

TEST(Costmap, ObstacleLayerMarksAndRaysClear) {
  core::Arena arena("t");
  CostmapParams p = small_params(40);
  p.unknown_is_free = true;
  Costmap m;
  ASSERT_TRUE(m.init(arena, p));
  m.mark(30, 10);
  (void)m.update();
  EXPECT_EQ(m.cost(30, 10), kCostLethal);
  m.clear_ray(0, 10, 30, 10, false);  // the end stays: it is the hit
  (void)m.update();
  EXPECT_EQ(m.cost(30, 10), kCostLethal);
  EXPECT_EQ(m.obstacle_value(15, 10), kCostFree);
  m.clear_ray(0, 10, 35, 10, true);  // a later scan sees through it
  (void)m.update();
  EXPECT_EQ(m.cost(30, 10), kCostFree);
  m.mark(12, 12);
  (void)m.update();
  m.clear_obstacles_around(m.world_x(12), m.world_y(12), 0.2);
  (void)m.update();
  EXPECT_EQ(m.obstacle_value(12, 12), kCostUnknown);
  EXPECT_EQ(m.cost(12, 12), kCostFree);
}

// A sweep's rays against the same rays one by one in Nav2's order (every clear, then every
// mark), on a rolling window that has wrapped: the same obstacle layer whatever the points'
// order, with the rays to one end cell traced once; rays leaving the window clear what of
// them lies inside.
TEST(Costmap, SweepRaysClearThenMarkInAnyOrderAndTraceEachEndOnce) {
  std::mt19937 rng(3);
  core::Arena arena("t");
  CostmapParams p = small_params(60, true);
  p.unknown_is_free = true;
  Costmap a, b, ref;
  ASSERT_TRUE(a.init(arena, p));
  ASSERT_TRUE(b.init(arena, p));
  ASSERT_TRUE(ref.init(arena, p));
  for (Costmap* m : {&a, &b, &ref}) m->move_to(1.37, -0.81);  // storage wraps mid-window
  struct Ray {
    int ex, ey;
    Costmap::RayEnd end;
  };
  const int sx = a.cell_x(1.37), sy = a.cell_y(-0.81);
  std::uniform_int_distribution<int> off(-40, 40), kind(0, 2);
  for (int sweep = 0; sweep < 6; ++sweep) {
    std::vector<Ray> rays;
    for (int k = 0; k < 400; ++k) {
      // Few distinct ends: the same cells are hit, seen through and cut again and again.
      const int ex = sx + off(rng) / 10 * 10, ey = sy + off(rng) / 10 * 10;
      rays.push_back({ex, ey, static_cast<Costmap::RayEnd>(kind(rng))});
    }
    a.begin_sweep();
    for (const Ray& r : rays) a.sweep_ray(sx, sy, r.ex, r.ey, r.end);
    a.end_sweep();
    std::shuffle(rays.begin(), rays.end(), rng);
    b.begin_sweep();
    for (const Ray& r : rays) b.sweep_ray(sx, sy, r.ex, r.ey, r.end);
    b.end_sweep();
    for (const Ray& r : rays) {
      ref.clear_ray(sx, sy, r.ex, r.ey, r.end == Costmap::RayEnd::kClear);
    }
    for (const Ray& r : rays) {
      if (r.end == Costmap::RayEnd::kMark) ref.mark(r.ex, r.ey);
    }
  }
  int marked = 0;
  const CellBox w = ref.window();
  for (int y = w.y0; y < w.y1; ++y) {
    for (int x = w.x0; x < w.x1; ++x) {
      ASSERT_EQ(a.obstacle_value(x, y), ref.obstacle_value(x, y)) << x << "," << y;
      ASSERT_EQ(b.obstacle_value(x, y), ref.obstacle_value(x, y)) << x << "," << y;
      if (ref.obstacle_value(x, y) == kCostLethal) ++marked;
    }
  }
  EXPECT_GT(marked, 20);
  EXPECT_GT(a.sweep_rays_merged(), a.sweep_rays_traced());  // most rays shared an end
}

TEST(Costmap, SemanticLayerStairsLethalDoorsPassable) {
  core::Arena arena("t");
  Costmap m;
  ASSERT_TRUE(m.init(arena, small_params(40)));
  m.set_semantic(5, 5, kSemanticLethal);
  m.set_semantic(30, 30, kSemanticPassable);
  (void)m.update();
  EXPECT_EQ(m.cost(5, 5), kCostLethal);
  EXPECT_EQ(m.cost(30, 30), kCostFree);  // unknown, but a door opening
  EXPECT_EQ(m.cost(31, 31), kCostUnknown);
  m.set_static(30, 30, kCostLethal);  // something stands in the door: it wins
  (void)m.update();
  EXPECT_EQ(m.cost(30, 30), kCostLethal);
  m.clear_semantic();
  (void)m.update();
  EXPECT_EQ(m.cost(5, 5), kCostUnknown);
}

TEST(Costmap, RollingWindowKeepsCellsAndForgetsWhatLeaves) {
  core::Arena arena("t");
  CostmapParams p = small_params(40, true);
  p.unknown_is_free = true;
  Costmap m;
  ASSERT_TRUE(m.init(arena, p));
  m.move_to(0.0, 0.0);
  const int gx = m.cell_x(0.5), gy = m.cell_y(0.2);
  m.mark(gx, gy);
  const int far_x = m.cell_x(-0.9);
  m.mark(far_x, gy);
  (void)m.update();
  ASSERT_EQ(m.cost(gx, gy), kCostLethal);
  m.move_to(0.6, 0.0);  // 12 cells east: the west edge leaves
  (void)m.update();
  EXPECT_EQ(m.cost(gx, gy), kCostLethal);  // same world cell, same value, no copy
  EXPECT_FALSE(m.contains(far_x, gy));
  m.move_to(0.0, 0.0);  // back: the cell that left was forgotten
  (void)m.update();
  EXPECT_NE(m.cost(far_x, gy), kCostLethal);
  EXPECT_EQ(m.cost(gx, gy), kCostLethal);
  expect_matches_brute_force(m);
  m.move_to(50.0, 50.0);  // a jump: everything forgotten
  (void)m.update();
  EXPECT_EQ(m.cost(m.cell_x(50.0), m.cell_y(50.0)), kCostFree);
}

// --- planner ---

void random_grid(Costmap& m, std::mt19937& rng, double density) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int y = 0; y < m.ny(); ++y) {
    for (int x = 0; x < m.nx(); ++x) {
      const double r = u(rng);
      m.set_static(x, y,
                   r < density ? kCostLethal : (r < density + 0.05 ? kCostUnknown : kCostFree));
    }
  }
  (void)m.update_all();
}

TEST(GlobalPlanner, AStarIsAsCheapAsDijkstraOnSmallGrids) {
  std::mt19937 rng(11);
  int solved = 0;
  for (int trial = 0; trial < 30; ++trial) {
    core::Arena arena("t");
    Costmap m;
    CostmapParams cp = small_params(30);
    cp.inflation.inscribed_radius = 0.04;
    cp.inflation.inflation_radius = 0.2;
    ASSERT_TRUE(m.init(arena, cp));
    random_grid(m, rng, 0.08);
    GlobalPlanner astar, dijkstra;
    PlannerParams pp;
    pp.footprint_radius = 0.0;
    ASSERT_TRUE(astar.init(arena, m, pp));
    pp.use_astar = false;
    ASSERT_TRUE(dijkstra.init(arena, m, pp));
    std::uniform_real_distribution<double> pos(0.0, 1.5);
    const double sx = pos(rng), sy = pos(rng), gx = pos(rng), gy = pos(rng);
    const PlanStatus a = astar.plan(sx, sy, gx, gy, nullptr);
    const PlanStatus d = dijkstra.plan(sx, sy, gx, gy, nullptr);
    ASSERT_EQ(a, d);
    if (a != PlanStatus::kOk) continue;
    ++solved;
    EXPECT_DOUBLE_EQ(astar.path_cost(), dijkstra.path_cost());  // exact in integer costs
    EXPECT_LE(astar.expansions(), dijkstra.expansions());
    for (std::size_t i = 1; i < astar.path().size(); ++i) {  // the start cell is cleared
      const Waypoint& w = astar.path()[i];
      const std::uint8_t c = m.cost_at(w.x, w.y);
      EXPECT_TRUE(c < kCostInscribed || c == kCostUnknown) << int{c};
    }
  }
  EXPECT_GT(solved, 15);
}

TEST(GlobalPlanner, UnknownStartFootprintGoalAndFailures) {
  core::Arena arena("t");
  Costmap m;
  CostmapParams cp = small_params(60);
  ASSERT_TRUE(m.init(arena, cp));
  for (int y = 0; y < 60; ++y) {
    for (int x = 0; x < 60; ++x) m.set_static(x, y, x < 30 ? kCostFree : kCostUnknown);
  }
  (void)m.update_all();
  GlobalPlanner g;
  PlannerParams pp;
  pp.footprint_radius = 0.3;
  ASSERT_TRUE(g.init(arena, m, pp));
  EXPECT_EQ(g.plan(0.5, 1.5, 2.5, 1.5, nullptr), PlanStatus::kOk);  // through unknown
  g.params().allow_unknown = false;
  EXPECT_EQ(g.plan(0.5, 1.5, 2.5, 1.5, nullptr), PlanStatus::kGoalUnknown);
  EXPECT_EQ(g.plan(0.5, 1.5, 4.5, 1.5, nullptr), PlanStatus::kGoalOutside);
  // A wall across the known half: no path without unknown space.
  for (int y = 0; y < 60; ++y) m.set_static(20, y, kCostLethal);
  (void)m.update();
  EXPECT_EQ(g.plan(0.5, 1.5, 1.4, 1.5, nullptr), PlanStatus::kNoPath);
  EXPECT_EQ(g.plan(0.5, 1.5, m.world_x(20), 1.5, nullptr), PlanStatus::kGoalBlocked);
  // A start inside the wall's inflation (0.1 m from it) is cleared over the footprint.
  EXPECT_EQ(g.plan(m.world_x(22), 1.5, 1.4, 0.5, nullptr), PlanStatus::kOk);
  EXPECT_GT(g.path_length(), 0.3);
}

// A clock that moves 1 ms each time it is read: a time budget must stop the search.
class TickingClock final : public hal::Clock {
 public:
  [[nodiscard]] core::TimeNs now() const override { return t_ += core::from_ms(1); }
  void sleep_until(core::TimeNs) override {}

 private:
  mutable core::TimeNs t_ = 0;
};

TEST(GlobalPlanner, TimeBudgetEndsTheSearchWithTheReason) {
  core::Arena arena("t");
  Costmap m;
  ASSERT_TRUE(m.init(arena, small_params(400)));
  for (int y = 0; y < 400; ++y) {
    for (int x = 0; x < 400; ++x) m.set_static(x, y, kCostFree);
  }
  for (int y = 0; y < 380; ++y) m.set_static(200, y, kCostLethal);  // a long detour
  (void)m.update_all();
  GlobalPlanner g;
  PlannerParams pp;
  pp.use_astar = false;
  pp.time_budget_s = 0.003;
  ASSERT_TRUE(g.init(arena, m, pp));
  TickingClock clock;
  EXPECT_EQ(g.plan(1.0, 1.0, 19.0, 1.0, &clock), PlanStatus::kTimeout);
  EXPECT_STREQ(plan_status_name(PlanStatus::kTimeout), "planning time budget exceeded");
  EXPECT_EQ(g.plan(1.0, 1.0, 19.0, 1.0, nullptr), PlanStatus::kOk);
  EXPECT_GT(g.path_length(), 2 * 19.0);
  // The map blocks the path: detected, then a new plan goes around.
  for (int y = 380; y < 400; ++y) m.set_static(200, y, kCostLethal);
  (void)m.update();
  EXPECT_TRUE(g.path_blocked(0, 1.0, 1.0));
}

// --- DWA ---

// A fixed map for the planner's footprint: inscribed radius 0.25 m, inflation to 0.6 m, the
// distance field to 1.6 m.
CostmapParams dwa_params(int n) {
  CostmapParams cp = small_params(n);
  cp.inflation.inscribed_radius = 0.25;
  cp.inflation.inflation_radius = 0.6;
  cp.inflation.distance_cap = 1.6;
  return cp;
}

struct Disc {
  double x, y, r;
};

// Exact ground truth: does the footprint rectangle at `p` overlap a disc?
bool hits(const core::Pose2& p, const std::vector<Disc>& discs, double hl, double hw) {
  const double c = std::cos(p.yaw), s = std::sin(p.yaw);
  for (const Disc& d : discs) {
    const double dx = d.x - p.x, dy = d.y - p.y;
    const double lx = c * dx + s * dy, ly = -s * dx + c * dy;
    const double qx = std::max(0.0, std::fabs(lx) - hl), qy = std::max(0.0, std::fabs(ly) - hw);
    if (qx * qx + qy * qy < d.r * d.r) return true;
  }
  return false;
}

void rasterise(Costmap& m, const std::vector<Disc>& discs) {
  const CellBox w = m.window();
  for (int y = w.y0; y < w.y1; ++y) {
    for (int x = w.x0; x < w.x1; ++x) {
      bool occ = false;
      for (const Disc& d : discs) {
        // A cell is lethal when any part of it is inside the disc.
        const double cx = m.world_x(x), cy = m.world_y(y), h = 0.5 * m.resolution();
        const double qx = std::max(0.0, std::fabs(cx - d.x) - h);
        const double qy = std::max(0.0, std::fabs(cy - d.y) - h);
        occ = occ || qx * qx + qy * qy <= d.r * d.r;
      }
      m.set_static(x, y, occ ? kCostLethal : kCostFree);
    }
  }
  (void)m.update_all();
}

TEST(Dwa, NeverChoosesACollidingTrajectoryInAnyMode) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int chosen = 0;
  for (StepMode mode :
       {StepMode::kFine, StepMode::kCoarse, StepMode::kHybrid, StepMode::kContinuous}) {
    for (int trial = 0; trial < 25; ++trial) {
      core::Arena arena("t");
      const CostmapParams cp = dwa_params(160);
      Costmap m;
      ASSERT_TRUE(m.init(arena, cp));
      std::vector<Disc> discs;
      for (int k = 0; k < 25; ++k)
        discs.push_back({8.0 * u(rng), 8.0 * u(rng), 0.03 + 0.3 * u(rng)});
      rasterise(m, discs);
      DwaParams dp;
      dp.mode = mode;
      dp.max_speed = 0.7;
      dp.rotate_enter = 10.0;  // sampling only
      DwaPlanner dwa;
      ASSERT_TRUE(dwa.init(arena, dp));
      core::Pose2 pose{1.0 + 6.0 * u(rng), 1.0 + 6.0 * u(rng), 2 * M_PI * u(rng)};
      if (hits(pose, discs, dp.half_length, dp.half_width)) continue;
      std::vector<Waypoint> path;
      const double gx = 1.0 + 6.0 * u(rng), gy = 1.0 + 6.0 * u(rng);
      for (int k = 0; k <= 100; ++k) {
        path.push_back({pose.x + (gx - pose.x) * k / 100.0, pose.y + (gy - pose.y) * k / 100.0});
      }
      ASSERT_TRUE(dwa.set_path(path.data(), path.size()));
      const VelocityCommand v{0.5 * u(rng), u(rng) - 0.5};
      const DwaResult r = dwa.compute(pose, v, m);
      if (!r.valid || r.at_goal) continue;
      ++chosen;
      // The chosen arc, sampled every centimetre against the true discs.
      const double T = dp.sim_time;
      const double len = std::max(std::fabs(r.command.linear) * T, 0.01);
      const int n = static_cast<int>(std::ceil(len / 0.01)) +
                    static_cast<int>(std::fabs(r.command.angular) * T / 0.01);
      for (int k = 0; k <= n; ++k) {
        const double t = T * k / n;
        core::Pose2 q{pose.x, pose.y, pose.yaw + r.command.angular * t};
        if (std::fabs(r.command.angular) < 1e-6) {
          q.x += r.command.linear * t * std::cos(pose.yaw);
          q.y += r.command.linear * t * std::sin(pose.yaw);
        } else {
          const double rr = r.command.linear / r.command.angular;
          q.x += rr * (std::sin(q.yaw) - std::sin(pose.yaw));
          q.y -= rr * (std::cos(q.yaw) - std::cos(pose.yaw));
        }
        ASSERT_FALSE(hits(q, discs, dp.half_length, dp.half_width))
            << step_mode_name(mode) << " trial " << trial << " t=" << t;
      }
    }
  }
  EXPECT_GT(chosen, 50);
}

TEST(Dwa, CoarseStepsDoNotTunnelThroughAThinWall) {
  core::Arena arena("t");
  const CostmapParams cp = dwa_params(160);
  Costmap m;
  ASSERT_TRUE(m.init(arena, cp));
  // One cell thick wall across x = 2.02 m; the path runs straight through it.
  std::vector<Disc> none;
  rasterise(m, none);
  for (int y = 0; y < 160; ++y) m.set_static(m.cell_x(2.02), y, kCostLethal);
  (void)m.update();
  DwaParams dp;
  dp.mode = StepMode::kCoarse;
  dp.max_speed = 0.7;
  DwaPlanner dwa;
  ASSERT_TRUE(dwa.init(arena, dp));
  std::vector<Waypoint> path;
  for (int k = 0; k <= 60; ++k) path.push_back({1.0 + 0.05 * k, 4.0});
  ASSERT_TRUE(dwa.set_path(path.data(), path.size()));
  const core::Pose2 pose{1.0, 4.0, 0.0};
  const DwaResult r = dwa.compute(pose, {0.7, 0.0}, m);
  // 0.7 m/s for 1.7 s would cross the wall (1.02 m ahead, footprint front 0.315 m): at coarse
  // steps the end pose lies beyond it, and only the gap check can see it.
  if (r.valid) {
    const double reach = r.command.linear * dp.sim_time + dp.half_length;
    EXPECT_LT(reach * std::fabs(std::cos(r.command.angular * dp.sim_time * 0.5)), 1.02 + 0.05)
        << "chose v=" << r.command.linear;
  }
  EXPECT_GT(r.rejected, 0U);
}

TEST(Dwa, StepFollowsObstacleDistanceAndEndPoseIsEvaluated) {
  core::Arena arena("t");
  const CostmapParams cp = dwa_params(160);
  Costmap m;
  ASSERT_TRUE(m.init(arena, cp));
  rasterise(m, {{4.0, 4.0, 0.2}});
  std::vector<Waypoint> path;
  for (int k = 0; k <= 100; ++k) path.push_back({0.5 + 0.05 * k, 6.5});
  auto step_at = [&](StepMode mode, double x, double y) {
    DwaParams dp;
    dp.mode = mode;
    DwaPlanner dwa;
    core::Arena a("d");
    EXPECT_TRUE(dwa.init(a, dp));
    EXPECT_TRUE(dwa.set_path(path.data(), path.size()));
    const DwaResult r = dwa.compute({x, y, 0.0}, {0.3, 0.0}, m);
    return std::make_pair(r.step, r.poses);
  };
  // Continuous: clamp(d - r_inscribed, fine, coarse).
  const double d_near = m.distance_at(4.0, 4.6);
  EXPECT_NEAR(step_at(StepMode::kContinuous, 4.0, 4.6).first, std::clamp(d_near - 0.25, 0.25, 0.85),
              1e-6);
  EXPECT_NEAR(step_at(StepMode::kContinuous, 1.0, 7.0).first, 0.85, 1e-9);  // open space
  EXPECT_NEAR(step_at(StepMode::kHybrid, 4.0, 5.2).first, 0.25, 1e-9);      // < 1.5 m
  EXPECT_NEAR(step_at(StepMode::kHybrid, 1.0, 7.0).first, 0.85, 1e-9);
  // Even a coarse step evaluates at least the end pose of every sample.
  const auto [step, poses] = step_at(StepMode::kCoarse, 1.0, 7.0);
  EXPECT_NEAR(step, 0.85, 1e-9);
  EXPECT_GE(poses, 20U * 20U);
}

TEST(Dwa, RotateInPlaceHasHysteresis) {
  core::Arena arena("t");
  Costmap m;
  CostmapParams cp = small_params(160);
  ASSERT_TRUE(m.init(arena, cp));
  rasterise(m, {});
  DwaParams dp;
  DwaPlanner dwa;
  ASSERT_TRUE(dwa.init(arena, dp));
  std::vector<Waypoint> path;
  for (int k = 0; k <= 80; ++k) path.push_back({4.0, 2.0 + 0.05 * k});  // north
  ASSERT_TRUE(dwa.set_path(path.data(), path.size()));
  // Heading error 1.2 rad (> enter 1.0): turns in place toward the path.
  DwaResult r = dwa.compute({4.0, 2.0, M_PI / 2 - 1.2}, {}, m);
  EXPECT_TRUE(r.rotating);
  EXPECT_GT(r.command.angular, 0.0);
  EXPECT_DOUBLE_EQ(r.command.linear, 0.0);
  // 0.6 rad: still turning (above exit 0.35), where a fresh planner would drive.
  r = dwa.compute({4.0, 2.0, M_PI / 2 - 0.6}, {0.0, 0.5}, m);
  EXPECT_TRUE(r.rotating);
  r = dwa.compute({4.0, 2.0, M_PI / 2 - 0.2}, {0.0, 0.5}, m);
  EXPECT_FALSE(r.rotating);
  DwaPlanner fresh;
  ASSERT_TRUE(fresh.init(arena, dp));
  ASSERT_TRUE(fresh.set_path(path.data(), path.size()));
  EXPECT_FALSE(fresh.compute({4.0, 2.0, M_PI / 2 - 0.6}, {}, m).rotating);
}

// The footprint's clearance bound against brute force over every lethal cell centre: never
// more than the true distance from the grown rectangle, and tight enough to prove most poses
// near (not touching) obstacles free, where the circumscribed disc cannot; the exact
// clearance equal to it.
TEST(Dwa, ClearanceBoundIsALowerBoundAndProvesPosesNearObstaclesFree) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  core::Arena arena("t");
  const CostmapParams cp = dwa_params(120);
  Costmap m;
  ASSERT_TRUE(m.init(arena, cp));
  std::vector<Disc> discs;
  for (int k = 0; k < 30; ++k) discs.push_back({6.0 * u(rng), 6.0 * u(rng), 0.03 + 0.2 * u(rng)});
  rasterise(m, discs);
  std::vector<std::pair<double, double>> lethal;
  for (int y = 0; y < 120; ++y) {
    for (int x = 0; x < 120; ++x) {
      if (m.cost(x, y) == kCostLethal) lethal.emplace_back(m.world_x(x), m.world_y(y));
    }
  }
  DwaParams dp;
  DwaPlanner dwa;
  ASSERT_TRUE(dwa.init(arena, dp));
  std::vector<Waypoint> path{{3.0, 3.0}, {3.5, 3.0}};
  ASSERT_TRUE(dwa.set_path(path.data(), path.size()));
  (void)dwa.compute({3.0, 3.0, 0.0}, {}, m);  // makes the cover for this resolution
  const double grow = 0.7072 * m.resolution();
  const double hl = dp.half_length + grow, hw = dp.half_width + grow;
  const double r_circ = std::hypot(dp.half_length, dp.half_width);
  int near = 0, proved = 0, collided = 0;
  for (int k = 0; k < 8000; ++k) {
    const core::Pose2 p{0.6 + 4.8 * u(rng), 0.6 + 4.8 * u(rng), 2 * M_PI * u(rng)};
    const float c = dwa.clearance(p.x, p.y, p.yaw, m);
    const double cs = std::cos(p.yaw), sn = std::sin(p.yaw);
    double truth = 1e9;  // distance from the grown rectangle to the nearest lethal centre
    for (auto [x, y] : lethal) {
      const double lx = cs * (x - p.x) + sn * (y - p.y), ly = -sn * (x - p.x) + cs * (y - p.y);
      truth = std::min(
          truth, std::hypot(std::max(0.0, std::fabs(lx) - hl), std::max(0.0, std::fabs(ly) - hw)));
    }
    ASSERT_LE(c, truth + 1e-4) << "pose " << p.x << "," << p.y << "," << p.yaw;
    const bool collides = dwa.footprint_collides(p, m);
    if (c >= 0.0F) {
      EXPECT_FALSE(collides);
    }
    // The exact clearance: the distance up to two cells, -1 exactly where it collides.
    const float exact = dwa.footprint_clearance(p, m);
    if (collides) {
      ++collided;
      ASSERT_EQ(exact, -1.0F);
    } else {
      ASSERT_NEAR(exact, std::min(truth, 2.0 * m.resolution()), 1e-4);
    }
    // In the band the circumscribed disc leaves to the exact footprint check.
    const double d = m.distance_at(p.x, p.y);
    if (truth > 0.05 && d < r_circ + m.resolution()) {
      ++near;
      if (c >= 0.0F) ++proved;
    }
  }
  EXPECT_GT(collided, 100);
  EXPECT_GT(near, 200);
  EXPECT_GT(proved, near * 6 / 10) << proved << " of " << near;
}

// Driving down a corridor 0.3 m wider than the robot: the clearance bound proves the gaps
// between a trajectory's poses free instead of splitting each into 2^6 poses (119 000 lookups
// in this cycle without the bounds, 5 700 with them; the default mission's local_plan peaked
// at 120 ms on such cycles).
TEST(Dwa, ANarrowCorridorCostsFewLookups) {
  core::Arena arena("t");
  const CostmapParams cp = dwa_params(160);
  Costmap m;
  ASSERT_TRUE(m.init(arena, cp));
  rasterise(m, {});
  const int lo = m.cell_y(4.0 - 0.40), hi = m.cell_y(4.0 + 0.40);
  for (int x = 0; x < 160; ++x) {
    m.set_static(x, lo, kCostLethal);
    m.set_static(x, hi, kCostLethal);
  }
  (void)m.update_all();
  DwaParams dp;
  DwaPlanner dwa;
  ASSERT_TRUE(dwa.init(arena, dp));
  std::vector<Waypoint> path;
  for (int k = 0; k <= 100; ++k) path.push_back({1.0 + 0.05 * k, 4.0});
  ASSERT_TRUE(dwa.set_path(path.data(), path.size()));
  const DwaResult r = dwa.compute({2.0, 4.0, 0.0}, {0.4, 0.0}, m);
  ASSERT_TRUE(r.valid);
  EXPECT_GT(r.command.linear, 0.3);  // still drives on down the corridor
  EXPECT_LT(r.poses, 10000U) << r.poses << " lookups";
}

// --- recovery and navigator ---

TEST(Recovery, BackUpStopsAtItsDistanceAndAtAnObstacleBehind) {
  core::Arena arena("t");
  CostmapParams cp = small_params(160);
  cp.unknown_is_free = true;
  Costmap m;
  ASSERT_TRUE(m.init(arena, cp));
  rasterise(m, {});
  DwaPlanner dwa;
  ASSERT_TRUE(dwa.init(arena, DwaParams{}));
  RecoveryParams rp;
  Recovery rec(rp);
  core::Pose2 pose{4.0, 4.0, 0.0};
  rec.begin(RecoveryKind::kBackUp, pose, 0);
  core::TimeNs t = 0;
  int cycles = 0;
  for (;; ++cycles) {
    const Recovery::Step s = rec.step(pose, t, m, dwa);
    if (s.done) {
      EXPECT_FALSE(s.aborted);
      break;
    }
    EXPECT_LT(s.command.linear, 0.0);
    pose.x += s.command.linear * 0.1;
    t += core::from_ms(100);
    ASSERT_LT(cycles, 100);
  }
  EXPECT_NEAR(4.0 - pose.x, rp.backup_distance, 0.02);
  // A wall 0.1 m behind the footprint: aborted at once.
  rasterise(m, {{4.0 - 0.315 - 0.15, 4.0, 0.05}});
  rec.begin(RecoveryKind::kBackUp, {4.0, 4.0, 0.0}, 0);
  const Recovery::Step s = rec.step({4.0, 4.0, 0.0}, 0, m, dwa);
  EXPECT_TRUE(s.done);
  EXPECT_TRUE(s.aborted);
  // A rotation that never turns (wheels slipping) ends at its time limit.
  rasterise(m, {});
  rec.begin(RecoveryKind::kRotate, {4.0, 4.0, 0.0}, 0);
  EXPECT_FALSE(rec.step({4.0, 4.0, 0.0}, core::from_seconds(1.0), m, dwa).done);
  const Recovery::Step late =
      rec.step({4.0, 4.0, 0.0}, core::from_seconds(rp.rotate_time + 0.1), m, dwa);
  EXPECT_TRUE(late.done);
  EXPECT_TRUE(late.aborted);
}

struct NavWorld {
  core::Arena arena{"nav"};
  Costmap global, local;
  GlobalPlanner planner;
  DwaPlanner dwa;
  Navigator nav;
  explicit NavWorld(const std::vector<Disc>& discs, const NavigatorParams& np = {}) {
    const CostmapParams cp = dwa_params(200);
    EXPECT_TRUE(global.init(arena, cp));
    EXPECT_TRUE(local.init(arena, cp));
    rasterise(global, discs);
    rasterise(local, discs);
    PlannerParams pp;
    EXPECT_TRUE(planner.init(arena, global, pp));
    EXPECT_TRUE(dwa.init(arena, DwaParams{}));
    EXPECT_TRUE(nav.init(arena, 4, np, planner, dwa));
  }
  // Ideal unicycle at 10 Hz; returns the cycles run.
  int run(core::Pose2& pose, int max_cycles) {
    VelocityCommand v{};
    core::TimeNs t = 0;
    int k = 0;
    for (; k < max_cycles && !nav.done(); ++k) {
      const NavOutput o = nav.update(t, pose, v, local, false, 1.0, nullptr);
      v = o.command;
      pose.yaw += v.angular * 0.1;
      pose.x += v.linear * 0.1 * std::cos(pose.yaw);
      pose.y += v.linear * 0.1 * std::sin(pose.yaw);
      t += core::from_ms(100);
    }
    return k;
  }
};

TEST(Navigator, ReachesAGoalAroundObstacles) {
  std::vector<Disc> discs{{4.0, 4.0, 0.6}, {6.0, 6.5, 0.4}, {3.0, 7.0, 0.3}};
  NavWorld w(discs);
  ASSERT_TRUE(w.nav.add_goal(8.0, 8.0));
  core::Pose2 pose{1.0, 1.0, 0.0};
  w.run(pose, 2000);
  ASSERT_TRUE(w.nav.done());
  const GoalRecord& g = w.nav.goal(0);
  EXPECT_EQ(g.outcome, GoalOutcome::kReached);
  EXPECT_LT(std::hypot(pose.x - 8.0, pose.y - 8.0), 0.25);
  EXPECT_GT(g.planned_length, std::hypot(7.0, 7.0) - 0.1);
  EXPECT_NEAR(g.driven, g.planned_length, 0.25 * g.planned_length);
}

TEST(Navigator, AGoalInsideAnObstacleIsReportedInfeasibleInBoundedTime) {
  NavWorld w({{5.0, 5.0, 0.6}});
  ASSERT_TRUE(w.nav.add_goal(5.0, 5.0));
  ASSERT_TRUE(w.nav.add_goal(8.0, 2.0));  // the mission goes on after the failure
  core::Pose2 pose{1.0, 1.0, 0.0};
  const int cycles = w.run(pose, 3000);
  ASSERT_TRUE(w.nav.done());
  EXPECT_EQ(w.nav.goal(0).outcome, GoalOutcome::kInfeasible);
  EXPECT_STREQ(w.nav.goal(0).reason, "goal in an obstacle");
  EXPECT_EQ(w.nav.goal(1).outcome, GoalOutcome::kReached);
  EXPECT_LT(cycles, 3000);
}

TEST(Navigator, RecoveriesAreBoundedWhenBoxedIn) {
  // The robot is caged: a ring of discs around it, the goal outside. Planning clears the start
  // footprint, so a path exists out of the cage's inflation, but no trajectory does.
  std::vector<Disc> cage;
  for (int k = 0; k < 24; ++k) {
    const double a = 2 * M_PI * k / 24;
    cage.push_back({5.0 + 0.6 * std::cos(a), 5.0 + 0.6 * std::sin(a), 0.1});
  }
  NavigatorParams np;
  np.max_recoveries = 4;
  NavWorld w(cage, np);
  ASSERT_TRUE(w.nav.add_goal(9.0, 9.0));
  core::Pose2 pose{5.0, 5.0, 0.0};
  w.run(pose, 5000);
  ASSERT_TRUE(w.nav.done());
  const GoalRecord& g = w.nav.goal(0);
  EXPECT_EQ(g.outcome, GoalOutcome::kInfeasible);
  EXPECT_LE(g.recoveries, np.max_recoveries);
  EXPECT_LT(std::hypot(pose.x - 5.0, pose.y - 5.0), 0.3);  // never drove into the cage
}

}  // namespace
}  // namespace strider::nav
