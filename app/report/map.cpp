// DIR/map.png: the run seen from above (docs/report.md): lidar hits, ground-truth outlines,
// door openings and stair flights, the true path, start, goals, collisions, detections and a
// scale bar.
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <string>

#include "image_file.hpp"
#include "runtime_parts.hpp"
#include "sim_backend.hpp"

namespace strider::app {

namespace {

struct View {
  double x0, y1, scale;  // world x of column 0, world y of row 0, pixels per metre
  [[nodiscard]] cv::Point px(double x, double y) const {
    return {static_cast<int>(std::lround((x - x0) * scale)),
            static_cast<int>(std::lround((y1 - y) * scale))};
  }
};

void rect(cv::Mat& img, const View& v, double cx, double cy, double yaw, double hl, double hw,
          const cv::Scalar& colour, int thickness) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  cv::Point pts[4];
  const double corners[4][2] = {{-hl, -hw}, {hl, -hw}, {hl, hw}, {-hl, hw}};
  for (int i = 0; i < 4; ++i) {
    pts[i] = v.px(cx + c * corners[i][0] - s * corners[i][1],
                  cy + s * corners[i][0] + c * corners[i][1]);
  }
  if (thickness < 0) {
    cv::fillConvexPoly(img, pts, 4, colour, cv::LINE_AA);
  } else {
    cv::polylines(img, std::vector<cv::Point>(pts, pts + 4), true, colour, thickness, cv::LINE_AA);
  }
}

}  // namespace

bool Runtime::write_map(const std::string& path, ErrorText& error) const {
  const Parts& p = *parts_;
  // The picture is the simulator's view (true outlines and path); a real robot's map is
  // occupancy.png.
  if (p.backend->sim() == nullptr) return true;
  const SimBackend& sim = *p.backend->sim();
  const hal::sim::SimWorld& w = sim.world();
  const double wx = w.max_x() - w.min_x(), wy = w.max_y() - w.min_y();
  const double scale = std::min(40.0, 2000.0 / std::max(wx, wy));
  const int margin = 80;  // pixels below the map for the legend
  const View v{w.min_x(), w.max_y(), scale};
  const int cols = static_cast<int>(std::ceil(wx * scale)),
            rows = static_cast<int>(std::ceil(wy * scale));
  cv::Mat img(rows + margin, cols, CV_8UC3, cv::Scalar(255, 255, 255));

  // Lidar hits between 0.1 and 2 m, darker where more points fell.
  const perception::HitGrid& g = p.map;
  const int cell = std::max(1, static_cast<int>(std::lround(g.resolution() * scale)));
  for (int j = 0; j < g.ny(); ++j) {
    for (int i = 0; i < g.nx(); ++i) {
      const std::uint16_t n = g.at(i, j);
      if (n == 0) continue;
      const double k = std::min(1.0, std::log1p(static_cast<double>(n)) / std::log(200.0));
      const auto shade = static_cast<int>(std::lround(200.0 - 170.0 * k));
      const cv::Point a = v.px(g.x0() + i * g.resolution(), g.y0() + (j + 1) * g.resolution());
      cv::rectangle(img, cv::Rect(a.x, a.y, cell, cell), cv::Scalar(shade, shade, shade),
                    cv::FILLED);
    }
  }

  // Ground truth: solid outlines, door openings (red) and stair flights (green), thin.
  for (std::size_t i = 0; i < w.solid_count(); ++i) {
    const hal::sim::Solid& s = w.solid(i);
    const bool stair = s.kind == hal::sim::Surface::kStair;
    const cv::Scalar colour = stair                               ? cv::Scalar(90, 160, 90)
                              : s.kind == hal::sim::Surface::kBox ? cv::Scalar(60, 110, 170)
                                                                  : cv::Scalar(140, 110, 80);
    rect(img, v, s.cx, s.cy, std::atan2(s.s, s.c), s.hx, s.hy, colour, 1);
  }
  const hal::sim::WorldSpec& ws = config_.world.spec;
  for (const hal::sim::DoorSpec& d : ws.doors) {
    rect(img, v, d.center[0], d.center[1], d.yaw, 0.5 * d.width, 0.12, cv::Scalar(150, 150, 255),
         1);
  }
  for (const hal::sim::RecessSpec& r : ws.recesses) {  // not doors: outlined orange
    rect(img, v, r.center[0], r.center[1], r.yaw, 0.5 * r.width, 0.12, cv::Scalar(40, 160, 240), 1);
  }
  for (const hal::sim::StairSpec& st : ws.stairs) {
    const double len = st.steps * st.run;
    rect(img, v, st.base[0] + 0.5 * len * std::cos(st.yaw),
         st.base[1] + 0.5 * len * std::sin(st.yaw), st.yaw, 0.5 * len, 0.5 * st.width,
         cv::Scalar(120, 210, 120), 2);
  }

  // Goal navigation: the last global plan, thin magenta, under the true path.
  if (p.goals_mode) {
    std::vector<cv::Point> plan;
    for (const nav::Waypoint& wp : p.planner.path()) plan.push_back(v.px(wp.x, wp.y));
    if (plan.size() >= 2) cv::polylines(img, plan, false, cv::Scalar(200, 40, 200), 1, cv::LINE_AA);
  }
  // The true path, start and goals.
  const auto& traj = sim.plant().trajectory();
  std::vector<cv::Point> line;
  for (const hal::sim::TrajectoryPoint& t : traj) line.push_back(v.px(t.pose.x, t.pose.y));
  if (line.size() >= 2) cv::polylines(img, line, false, cv::Scalar(200, 80, 20), 2, cv::LINE_AA);
  const core::Pose2& s0 = config_.world.start;
  cv::circle(img, v.px(s0.x, s0.y), 6, cv::Scalar(40, 160, 40), cv::FILLED, cv::LINE_AA);
  for (std::size_t i = 0; i < config_.world.goals.size(); ++i) {
    const auto& goal = config_.world.goals[i];
    const cv::Point c = v.px(goal[0], goal[1]);
    cv::drawMarker(img, c, cv::Scalar(0, 140, 255), cv::MARKER_STAR, 16, 2, cv::LINE_AA);
    // Outcome: a green ring reached, a red cross infeasible.
    if (p.goals_mode && i < p.navigator.goal_count()) {
      const nav::GoalOutcome o = p.navigator.goal(i).outcome;
      if (o == nav::GoalOutcome::kReached) {
        cv::circle(img, c, 11, cv::Scalar(40, 170, 40), 2, cv::LINE_AA);
      } else if (o == nav::GoalOutcome::kInfeasible) {
        cv::drawMarker(img, c, cv::Scalar(0, 0, 220), cv::MARKER_TILTED_CROSS, 22, 3, cv::LINE_AA);
      }
    }
  }
  for (const hal::sim::CollisionEvent& c : sim.plant().collision_events()) {
    cv::drawMarker(img, v.px(c.x, c.y), cv::Scalar(0, 0, 0), cv::MARKER_TILTED_CROSS, 14, 2);
  }

  // Detections: doors red, stairs green.
  for (const Detection& d : p.door_detections) {
    rect(img, v, d.x, d.y, d.yaw, 0.5 * std::max(0.3, d.size), 0.15, cv::Scalar(0, 0, 230), -1);
  }
  // The camera's individual stair detections (magenta ticks across the edges), then the
  // flights: a green triangle, ringed in magenta when the camera saw the flight.
  const StairVisionTask& sv = p.stair_task;
  const std::size_t marks = std::min(sv.mark_count, StairVisionTask::kMarks);
  for (std::size_t i = 0; i < marks; ++i) {
    const CameraStairMark& m = sv.marks[i];
    const double hx = -std::sin(m.yaw) * 0.5 * m.width, hy = std::cos(m.yaw) * 0.5 * m.width;
    cv::line(img, v.px(m.x - hx, m.y - hy), v.px(m.x + hx, m.y + hy), cv::Scalar(200, 0, 200), 1,
             cv::LINE_AA);
  }
  for (const Detection& d : p.stair_detections) {
    cv::drawMarker(img, v.px(d.x, d.y), cv::Scalar(0, 170, 0), cv::MARKER_TRIANGLE_UP, 22, 3);
    if ((d.sensors & perception::kSeenByCamera) != 0) {
      cv::circle(img, v.px(d.x, d.y), 15, cv::Scalar(200, 0, 200), 2, cv::LINE_AA);
    }
  }

  // Legend and a scale bar (whole metres, about a fifth of the width).
  const int base = rows + 22;
  const double bar_m = std::max(1.0, std::floor(0.2 * wx));
  const int bar = static_cast<int>(std::lround(bar_m * scale));
  cv::rectangle(img, cv::Rect(10, base - 6, bar, 8), cv::Scalar(0, 0, 0), cv::FILLED);
  char text[160];
  std::snprintf(text, sizeof text, "%.0f m", bar_m);
  cv::putText(img, text, cv::Point(16 + bar, base + 2), cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  std::snprintf(
      text, sizeof text, "%s: %.1f m driven, %zu collisions, doors %zu / stairs %zu detected",
      ws.name.c_str(), sim.plant().distance(), static_cast<std::size_t>(sim.plant().collisions()),
      p.door_detections.size(), p.stair_detections.size());
  cv::putText(img, text, cv::Point(10, base + 46), cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
  // The legend in two short lines, so a narrow world's picture still holds it.
  cv::putText(img, "path: blue   plan: magenta   goals: ring reached, cross infeasible",
              cv::Point(std::min(cols - 10, 10 + bar + 70), base + 2), cv::FONT_HERSHEY_SIMPLEX,
              0.4, cv::Scalar(80, 80, 80), 1, cv::LINE_AA);
  cv::putText(img,
              "doors: red outline (truth), red fill (detected)   recesses: orange   stairs: green "
              "(magenta: camera)",
              cv::Point(10, base + 24), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(80, 80, 80), 1,
              cv::LINE_AA);
  std::string why;
  if (!write_image(path, img.data, img.cols, img.rows, 3, img.step, why)) {
    error.set("cannot write %s: %s", path.c_str(), why.c_str());
    return false;
  }
  return true;
}

}  // namespace strider::app
