#include "strider/app/eval.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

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

using Json = nlohmann::json;

const Json& member(const Json& obj, const char* key, const std::string& where) {
  const auto it = obj.find(key);
  if (it == obj.end()) throw std::runtime_error(where + "." + key + " missing");
  return *it;
}

// A number, or NaN for the null the report writes in place of a NaN or an infinity.
double number(const Json& v, const std::string& where) {
  if (v.is_null()) return std::numeric_limits<double>::quiet_NaN();
  if (!v.is_number()) throw std::runtime_error(where + " is not a number");
  return v.get<double>();
}

const Json& array(const Json& v, const std::string& where) {
  if (!v.is_array()) throw std::runtime_error(where + " is not a list");
  return v;
}

std::vector<Detection> detections(const Json& list, const char* size_key,
                                  const std::string& where) {
  std::vector<Detection> out;
  const std::size_t n = array(list, where).size();
  for (std::size_t i = 0; i < n; ++i) {
    const std::string at = where + "[" + std::to_string(i) + "]";
    const Json& d = list[i];
    if (!d.is_object()) throw std::runtime_error(at + " is not an object");
    Detection det;
    det.x = number(member(d, "x", at), at + ".x");
    det.y = number(member(d, "y", at), at + ".y");
    det.yaw = number(member(d, "yaw", at), at + ".yaw");
    det.size = number(member(d, size_key, at), at + "." + size_key);
    det.score = number(member(d, "score", at), at + ".score");
    if (std::isnan(det.score)) det.score = -std::numeric_limits<double>::infinity();
    out.push_back(det);
  }
  return out;
}

}  // namespace

ReportDetections read_report_json(std::string_view text) {
  Json r;
  try {
    r = Json::parse(text.begin(), text.end());
  } catch (const Json::parse_error& e) {
    throw std::runtime_error(std::string("not JSON: ") + e.what());
  }
  if (!r.is_object()) throw std::runtime_error("the report is not a JSON object");
  ReportDetections out;
  const Json& traj = array(member(r, "trajectory", "report"), "trajectory");
  for (std::size_t i = 0; i < traj.size(); ++i) {
    const std::string at = "trajectory[" + std::to_string(i) + "]";
    const Json& p = array(traj[i], at);
    if (p.size() < 2) throw std::runtime_error(at + " has fewer than two numbers");
    const XY xy{number(p[0], at + "[0]"), number(p[1], at + "[1]")};
    if (std::isfinite(xy.x) && std::isfinite(xy.y)) out.trajectory.push_back(xy);
  }
  const Json& det = member(r, "detections", "report");
  if (!det.is_object()) throw std::runtime_error("detections is not an object");
  out.doors = detections(member(det, "doors", "detections"), "width", "detections.doors");
  out.stairs = detections(member(det, "stairs", "detections"), "steps", "detections.stairs");
  return out;
}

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
