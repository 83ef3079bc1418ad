#include "strider/app/eval.hpp"

#include <algorithm>
#include <cmath>

namespace strider::app {

namespace {

// Distance from a point to a flight's footprint (0 inside), and whether the point lies in the
// footprint grown by `margin`.
double footprint_distance(const hal::sim::StairSpec& s, double x, double y) {
  const double c = std::cos(s.yaw), sn = std::sin(s.yaw);
  const double qx = x - s.base[0], qy = y - s.base[1];
  const double u = c * qx + sn * qy, v = -sn * qx + c * qy;  // along / across the flight
  const double len = s.steps * s.run;
  const double du = u < 0.0 ? -u : (u > len ? u - len : 0.0);
  const double dv = std::fabs(v) > 0.5 * s.width ? std::fabs(v) - 0.5 * s.width : 0.0;
  return std::hypot(du, dv);
}

bool in_grown_footprint(const hal::sim::StairSpec& s, double x, double y, double margin) {
  const double c = std::cos(s.yaw), sn = std::sin(s.yaw);
  const double qx = x - s.base[0], qy = y - s.base[1];
  const double u = c * qx + sn * qy, v = -sn * qx + c * qy;
  return u >= -margin && u <= s.steps * s.run + margin && std::fabs(v) <= 0.5 * s.width + margin;
}

template <typename Near, typename Match>
ClassScore score(std::size_t truths, std::vector<Detection> dets, const std::vector<bool>& counted,
                 Near near_fn, Match match_fn) {
  ClassScore out;
  std::stable_sort(dets.begin(), dets.end(),
                   [](const Detection& a, const Detection& b) { return a.score > b.score; });
  std::vector<bool> used(truths, false);
  for (const Detection& d : dets) {
    int best = -1;
    double best_d = 1e300;
    for (std::size_t g = 0; g < truths; ++g) {
      if (used[g] || !match_fn(g, d)) continue;
      const double dist = near_fn(g, d);
      if (dist < best_d) {
        best_d = dist;
        best = static_cast<int>(g);
      }
    }
    if (best < 0) {
      ++out.fp;
      continue;
    }
    used[static_cast<std::size_t>(best)] = true;
    if (counted[static_cast<std::size_t>(best)]) {
      ++out.tp;
    } else {
      ++out.ignored;
    }
  }
  for (std::size_t g = 0; g < truths; ++g) {
    if (counted[g] && !used[g]) ++out.fn;
  }
  return out;
}

}  // namespace

EvalResult evaluate(const hal::sim::WorldSpec& world, const std::vector<XY>& trajectory,
                    std::vector<Detection> doors, std::vector<Detection> stairs) {
  EvalResult r;
  auto visited = [&](auto distance_to) {
    for (const XY& p : trajectory) {
      if (distance_to(p.x, p.y) <= kVisitedRadius) return true;
    }
    return false;
  };
  std::vector<bool> door_counted, stair_counted;
  for (const hal::sim::DoorSpec& d : world.doors) {
    door_counted.push_back(
        visited([&](double x, double y) { return std::hypot(x - d.center[0], y - d.center[1]); }));
  }
  for (const hal::sim::StairSpec& s : world.stairs) {
    stair_counted.push_back(
        visited([&](double x, double y) { return footprint_distance(s, x, y); }));
  }
  r.doors = score(
      world.doors.size(), std::move(doors), door_counted,
      [&](std::size_t g, const Detection& d) {
        return std::hypot(d.x - world.doors[g].center[0], d.y - world.doors[g].center[1]);
      },
      [&](std::size_t g, const Detection& d) {
        return std::hypot(d.x - world.doors[g].center[0], d.y - world.doors[g].center[1]) <=
               kDoorMatchRadius;
      });
  r.stairs = score(
      world.stairs.size(), std::move(stairs), stair_counted,
      [&](std::size_t g, const Detection& d) {
        return footprint_distance(world.stairs[g], d.x, d.y);
      },
      [&](std::size_t g, const Detection& d) {
        return in_grown_footprint(world.stairs[g], d.x, d.y, kStairFootprintMargin);
      });
  return r;
}

}  // namespace strider::app
