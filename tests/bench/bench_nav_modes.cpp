// The multi-terrain thesis' adaptive-planning experiment, rebuilt in simulation: three kinds of
// environment (random boxes, sparse circles, dense circles), start (0, 0), goal (15, 15), eight
// start headings 45 degrees apart, and the DWA's step modes: coarse, fine, hybrid (the thesis'
// binary switch at 1.5 m) and continuous (Strider's). The robot is the P3-AT footprint with
// its acceleration limits; the map is known (the experiment compares local planning, not
// mapping); the navigator (A*, DWA, recovery) drives an ideal unicycle at 10 Hz and every
// 10 ms of motion is checked against the true shapes.
//
// Prints one row per environment and mode: goals reached, mean path length and travel time
// over the reached runs, collisions, the DWA's mean host time and pose lookups per cycle.
// "legacy steps" rows use ROS base_local_planner's step count and pose sequence (no end pose,
// no gap check) with the same step sizes: the thesis' planner as it was built on.
// Usage: strider_bench_nav_modes [--seeds N]   (default 3 maps of each kind)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "strider/core/arena.hpp"
#include "strider/nav/costmap.hpp"
#include "strider/nav/dwa.hpp"
#include "strider/nav/global_planner.hpp"
#include "strider/nav/navigator.hpp"

namespace strider {
namespace {

struct Shape {
  bool circle;
  double x, y, a, b, yaw;  // circle: radius a; box: half sizes a, b
};

constexpr double kHalfLength = 0.315, kHalfWidth = 0.25;

bool footprint_hits(const core::Pose2& p, const std::vector<Shape>& shapes) {
  const double c = std::cos(p.yaw), s = std::sin(p.yaw);
  for (const Shape& sh : shapes) {
    if (sh.circle) {
      const double dx = sh.x - p.x, dy = sh.y - p.y;
      const double lx = c * dx + s * dy, ly = -s * dx + c * dy;
      const double qx = std::max(0.0, std::fabs(lx) - kHalfLength);
      const double qy = std::max(0.0, std::fabs(ly) - kHalfWidth);
      if (qx * qx + qy * qy < sh.a * sh.a) return true;
    } else {
      // Separating axes of two rectangles.
      const double ax[2][2] = {{c, s}, {-s, c}};
      const double bc = std::cos(sh.yaw), bs = std::sin(sh.yaw);
      const double bx[2][2] = {{bc, bs}, {-bs, bc}};
      const double d[2] = {sh.x - p.x, sh.y - p.y};
      bool separated = false;
      for (int k = 0; k < 4 && !separated; ++k) {
        const double* n = k < 2 ? ax[k] : bx[k - 2];
        const double ra = kHalfLength * std::fabs(n[0] * ax[0][0] + n[1] * ax[0][1]) +
                          kHalfWidth * std::fabs(n[0] * ax[1][0] + n[1] * ax[1][1]);
        const double rb = sh.a * std::fabs(n[0] * bx[0][0] + n[1] * bx[0][1]) +
                          sh.b * std::fabs(n[0] * bx[1][0] + n[1] * bx[1][1]);
        separated = std::fabs(n[0] * d[0] + n[1] * d[1]) > ra + rb;
      }
      if (!separated) return true;
    }
  }
  return false;
}

bool cell_hits(double cx, double cy, double h, const Shape& sh) {
  if (sh.circle) {
    const double qx = std::max(0.0, std::fabs(cx - sh.x) - h);
    const double qy = std::max(0.0, std::fabs(cy - sh.y) - h);
    return qx * qx + qy * qy <= sh.a * sh.a;
  }
  const double c = std::cos(sh.yaw), s = std::sin(sh.yaw);
  const double dx = cx - sh.x, dy = cy - sh.y;
  const double lx = c * dx + s * dy, ly = -s * dx + c * dy;
  const double g = h * 1.4143;  // the cell's circumscribed radius: conservative
  return std::fabs(lx) <= sh.a + g && std::fabs(ly) <= sh.b + g;
}

enum class Env { kRandom, kSparse, kDense };
const char* env_name(Env e) {
  return e == Env::kRandom ? "random" : e == Env::kSparse ? "sparse circular" : "dense circular";
}

std::vector<Shape> make_env(Env e, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(-1.0, 16.0), u(0.0, 1.0);
  std::vector<Shape> shapes;
  const int n = e == Env::kRandom ? 45 : e == Env::kSparse ? 18 : 70;
  int tries = 0;
  while (static_cast<int>(shapes.size()) < n && tries++ < 10000) {
    Shape s{};
    s.x = pos(rng);
    s.y = pos(rng);
    if (e == Env::kRandom) {
      s.circle = false;
      s.a = 0.15 + 0.45 * u(rng);
      s.b = 0.15 + 0.45 * u(rng);
      s.yaw = M_PI * u(rng);
    } else {
      s.circle = true;
      s.a = e == Env::kSparse ? 0.3 + 0.3 * u(rng) : 0.15 + 0.25 * u(rng);
    }
    const double r = std::max(s.a, s.b);
    // Start and goal stay clear.
    if (std::hypot(s.x, s.y) < 1.2 + r || std::hypot(s.x - 15.0, s.y - 15.0) < 1.2 + r) continue;
    shapes.push_back(s);
  }
  return shapes;
}

struct Run {
  bool reached = false;
  double length = 0.0, time = 0.0, dwa_ms = 0.0, poses = 0.0;
  int collisions = 0;
};

Run run_once(const std::vector<Shape>& shapes, nav::StepMode mode, bool legacy, double heading) {
  core::Arena arena("modes");
  nav::CostmapParams cp;
  cp.origin_x = cp.origin_y = -3.0;
  cp.nx = cp.ny = 420;  // 21 m at 5 cm
  cp.inflation.inscribed_radius = kHalfWidth;
  cp.inflation.inflation_radius = 0.7;
  cp.inflation.cost_scaling_factor = 3.0;
  cp.inflation.distance_cap = 1.6;
  nav::Costmap map;
  Run out;
  if (!map.init(arena, cp)) return out;
  const double h = 0.5 * cp.resolution;
  for (int j = 0; j < cp.ny; ++j) {
    for (int i = 0; i < cp.nx; ++i) {
      bool occ = false;
      for (const Shape& s : shapes) occ = occ || cell_hits(map.world_x(i), map.world_y(j), h, s);
      map.set_static(i, j, occ ? nav::kCostLethal : nav::kCostFree);
    }
  }
  (void)map.update_all();
  nav::GlobalPlanner planner;
  nav::PlannerParams pp;
  pp.footprint_radius = std::hypot(kHalfLength, kHalfWidth);
  pp.time_budget_s = 0.0;
  nav::DwaParams dp;
  dp.mode = mode;
  dp.legacy_steps = legacy;
  dp.max_speed = 0.5;
  dp.half_length = kHalfLength;
  dp.half_width = kHalfWidth;
  nav::DwaPlanner dwa;
  nav::NavigatorParams np;
  np.goal_time_limit = 150.0;
  nav::Navigator navigator;
  if (!planner.init(arena, map, pp) || !dwa.init(arena, dp) ||
      !navigator.init(arena, 1, np, planner, dwa) || !navigator.add_goal(15.0, 15.0)) {
    return out;
  }
  core::Pose2 pose{0.0, 0.0, heading};
  nav::VelocityCommand v{};
  core::TimeNs t = 0;
  double cpu = 0.0;
  std::uint64_t cycles = 0;
  bool in_collision = false;
  while (!navigator.done() && t < core::from_seconds(200.0)) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::uint64_t before = navigator.dwa_cycles();
    const nav::NavOutput o = navigator.update(t, pose, v, map, false, 1.0, nullptr);
    if (navigator.dwa_cycles() != before) {
      cpu +=
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      out.poses += navigator.last_dwa().poses;
      ++cycles;
    }
    v = o.command;
    for (int k = 0; k < 10; ++k) {  // 100 ms of motion in 10 ms steps
      const double px = pose.x, py = pose.y;
      pose.yaw += v.angular * 0.01;
      pose.x += v.linear * 0.01 * std::cos(pose.yaw);
      pose.y += v.linear * 0.01 * std::sin(pose.yaw);
      out.length += std::hypot(pose.x - px, pose.y - py);
      const bool hit = footprint_hits(pose, shapes);
      if (hit && !in_collision) ++out.collisions;
      in_collision = hit;
    }
    t += core::from_ms(100);
  }
  const nav::GoalRecord& g = navigator.goal(0);
  out.reached = g.outcome == nav::GoalOutcome::kReached;
  out.time = core::to_seconds((g.ended >= 0 ? g.ended : t) - g.started);
  out.dwa_ms = cycles > 0 ? cpu / static_cast<double>(cycles) : 0.0;
  out.poses = cycles > 0 ? out.poses / static_cast<double>(cycles) : 0.0;
  return out;
}

}  // namespace
}  // namespace strider

int main(int argc, char** argv) {
  using namespace strider;
  int seeds = 3;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--seeds") == 0 && i + 1 < argc) seeds = std::atoi(argv[++i]);
  }
  std::printf(
      "| environment | mode | reached | path length (m) | time (s) | collisions | "
      "DWA ms/cycle | poses/cycle |\n|---|---|---|---|---|---|---|---|\n");
  for (Env e : {Env::kRandom, Env::kSparse, Env::kDense}) {
    struct Variant {
      nav::StepMode mode;
      bool legacy;
    };
    for (const Variant& var :
         {Variant{nav::StepMode::kCoarse, false}, Variant{nav::StepMode::kFine, false},
          Variant{nav::StepMode::kHybrid, false}, Variant{nav::StepMode::kContinuous, false},
          Variant{nav::StepMode::kCoarse, true}, Variant{nav::StepMode::kFine, true},
          Variant{nav::StepMode::kHybrid, true}}) {
      const nav::StepMode m = var.mode;
      int reached = 0, runs = 0, collisions = 0;
      double length = 0, time = 0, cpu = 0, poses = 0;
      for (int s = 0; s < seeds; ++s) {
        const std::vector<Shape> shapes = make_env(e, 100 + 17 * static_cast<unsigned>(s));
        for (int k = 0; k < 8; ++k) {
          const Run r = run_once(shapes, m, var.legacy, k * M_PI / 4);
          ++runs;
          collisions += r.collisions;
          cpu += r.dwa_ms;
          poses += r.poses;
          if (!r.reached) continue;
          ++reached;
          length += r.length;
          time += r.time;
        }
      }
      std::printf("| %s | %s%s | %d / %d | %.2f | %.1f | %d | %.3f | %.0f |\n", env_name(e),
                  nav::step_mode_name(m), var.legacy ? " (legacy steps)" : "", reached, runs,
                  reached > 0 ? length / reached : 0.0, reached > 0 ? time / reached : 0.0,
                  collisions, cpu / runs, poses / runs);
      std::fflush(stdout);
    }
  }
  return 0;
}
