#include "config_reader.hpp"

#include <algorithm>
#include <limits>

#include "strider/hal/sim/world_spec.hpp"

namespace strider::app {

namespace config_detail {

constexpr double kWorldMax = 1e4;  // m, coordinates
constexpr double kTwoPi = 2.0 * M_PI;

WorldConfig read_world(const std::string& file) {
  Reader top(load_file(file), file, "");
  WorldConfig w;
  hal::sim::WorldSpec& ws = w.spec;
  w.file = file;
  ws.name = top.string("name");
  ws.ceiling = top.number_or("ceiling", -1.0, 0.5, 100.0);
  each(top, "walls", 4096, [&](Reader& r, std::size_t) {
    hal::sim::WallSpec wall;
    const auto a = r.numbers<2>("a", -kWorldMax, kWorldMax);
    const auto b = r.numbers<2>("b", -kWorldMax, kWorldMax);
    std::copy(a.begin(), a.end(), wall.a);
    std::copy(b.begin(), b.end(), wall.b);
    wall.height = r.number("height", 0.05, 100.0);
    wall.thickness = r.number("thickness", 0.01, 5.0);
    if (std::hypot(b[0] - a[0], b[1] - a[1]) < 1e-3)
      r.fail("b", "expected a point distinct from a");
    ws.walls.push_back(wall);
  });
  if (ws.walls.empty()) top.fail("walls", "expected at least one wall");
  each(top, "doors", 4096, [&](Reader& r, std::size_t) {
    hal::sim::DoorSpec d;
    const auto c = r.numbers<2>("center", -kWorldMax, kWorldMax);
    std::copy(c.begin(), c.end(), d.center);
    d.yaw = r.number("yaw", -kTwoPi, kTwoPi);
    d.width = r.number("width", 0.3, 20.0);
    d.height = r.number("height", 0.5, 100.0);
    ws.doors.push_back(d);
  });
  each(top, "recesses", 4096, [&](Reader& r, std::size_t) {
    hal::sim::RecessSpec d;
    const auto c = r.numbers<2>("center", -kWorldMax, kWorldMax);
    std::copy(c.begin(), c.end(), d.center);
    d.yaw = r.number("yaw", -kTwoPi, kTwoPi);
    d.width = r.number("width", 0.1, 20.0);
    d.depth = r.number("depth", 0.01, 2.0);
    d.height = r.number("height", 0.1, 100.0);
    ws.recesses.push_back(d);
  });
  each(top, "stairs", 256, [&](Reader& r, std::size_t) {
    hal::sim::StairSpec st;
    const auto b = r.numbers<2>("base", -kWorldMax, kWorldMax);
    std::copy(b.begin(), b.end(), st.base);
    st.yaw = r.number("yaw", -kTwoPi, kTwoPi);
    st.steps = static_cast<int>(r.integer("steps", 1, 100));
    st.rise = r.number("rise", 0.01, 1.0);
    st.run = r.number("run", 0.05, 2.0);
    st.width = r.number("width", 0.2, 20.0);
    ws.stairs.push_back(st);
  });
  each(top, "boxes", 4096, [&](Reader& r, std::size_t) {
    hal::sim::BoxSpec bx;
    const auto c = r.numbers<3>("center", -kWorldMax, kWorldMax);
    const auto sz = r.numbers<3>("size", 0.01, 1000.0);
    std::copy(c.begin(), c.end(), bx.center);
    std::copy(sz.begin(), sz.end(), bx.size);
    bx.yaw = r.number("yaw", -kTwoPi, kTwoPi);
    if (bx.center[2] - 0.5 * bx.size[2] < -1e-9) {
      r.fail("center", "expected a box standing on or above the floor (center z >= size z / 2)");
    }
    ws.boxes.push_back(bx);
  });
  Reader robot = top.child("robot");
  {
    Reader s = robot.child("start");
    w.start.x = s.number("x", -kWorldMax, kWorldMax);
    w.start.y = s.number("y", -kWorldMax, kWorldMax);
    w.start.yaw = s.number("yaw", -kTwoPi, kTwoPi);
    s.finish();
  }
  for (const char* key : {"route", "goals"}) {
    auto& out = std::string(key) == "route" ? w.route : w.goals;
    if (!robot.has(key)) {
      robot.mark(key);
      continue;
    }
    const YAML::Node seq = robot.sequence(key, 0, 10000);
    for (std::size_t i = 0; i < seq.size(); ++i) {
      out.push_back(read_xy(robot, seq[i], std::string(key) + "[" + std::to_string(i) + "]"));
    }
  }
  robot.finish();
  top.finish();
  const hal::sim::SpecError e = hal::sim::validate(ws);
  if (!e.ok()) throw ConfigError(file + ": " + e.key + ": " + e.what);
  return w;
}

}  // namespace config_detail

WorldConfig load_world(const std::string& path) {
  return config_detail::read_world(path);
}

}  // namespace strider::app
