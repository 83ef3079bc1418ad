// The mission file, which names the others, and the fault schedule.
#include "config_reader.hpp"

#include <limits>

#include "strider/core/arena.hpp"
#include "strider/hal/sim/sim_world.hpp"

namespace strider::app {

using namespace config_detail;  // NOLINT(google-build-using-namespace): the loader's own helpers

namespace {

FaultConfig read_fault(Reader& r, const RobotConfig& robot) {
  FaultConfig f;
  const std::string kind = r.choice(
      "kind", {"sensor_dropout", "nan_ranges", "pose_jump", "kidnap", "set_pose", "can_bus_off",
               "heartbeat_loss", "estop_press", "estop_release", "command_silence", "reenable"});
  f.at = r.number("at", 0.0, 1e6);
  auto sensor = [&](bool ranges_only) {
    std::vector<const char*> names;
    if (robot.coronal_lidar) names.push_back("coronal_lidar");
    if (robot.horizontal_lidar) names.push_back("horizontal_lidar");
    if (robot.spinning_lidar) names.push_back("spinning_lidar");
    if (!ranges_only && robot.rgbd) names.push_back("rgbd");
    if (!ranges_only) names.push_back("imu");
    std::string v = r.has("sensor") ? r.string("sensor") : (r.mark("sensor"), std::string());
    std::string list;
    for (const char* n : names) {
      if (v == n) return v;
      list += (list.empty() ? "" : ", ") + std::string(n);
    }
    r.fail("sensor", "expected one of the robot's " + std::string(ranges_only ? "range " : "") +
                         "sensors: " + list + ", got '" + v + "'");
  };
  if (kind == "sensor_dropout" || kind == "nan_ranges") {
    f.kind = kind == "sensor_dropout" ? FaultKind::kSensorDropout : FaultKind::kNanRanges;
    f.sensor = sensor(f.kind == FaultKind::kNanRanges);
    f.duration = r.number("duration", 0.001, 1e5);
  } else if (kind == "pose_jump") {
    f.kind = FaultKind::kPoseJump;
    const auto j = r.numbers<3>("jump", -100.0, 100.0);
    std::copy(j.begin(), j.end(), f.jump);
  } else if (kind == "kidnap") {
    f.kind = FaultKind::kKidnap;
    const auto to = r.numbers<3>("to", -1e4, 1e4);
    std::copy(to.begin(), to.end(), f.jump);
  } else if (kind == "set_pose") {
    f.kind = FaultKind::kSetPose;
    const auto pose = r.numbers<3>("pose", -1e4, 1e4);
    std::copy(pose.begin(), pose.end(), f.jump);
  } else if (kind == "can_bus_off") {
    f.kind = FaultKind::kCanBusOff;
    f.duration = r.number("duration", 0.001, 1e5);
  } else if (kind == "heartbeat_loss") {
    f.kind = FaultKind::kHeartbeatLoss;
    const auto node = r.integer("node", 1, 127);
    const auto& l = robot.drives.left;
    const auto& rr = robot.drives.right;
    if (std::find(l.begin(), l.end(), node) == l.end() &&
        std::find(rr.begin(), rr.end(), node) == rr.end()) {
      r.fail("node",
             "expected the node id of one of the robot's drives, got " + std::to_string(node));
    }
    f.node = static_cast<std::uint8_t>(node);
    f.duration = r.number("duration", 0.001, 1e5);
  } else if (kind == "command_silence") {
    f.kind = FaultKind::kCommandSilence;
    f.duration = r.number("duration", 0.001, 1e5);
  } else if (kind == "reenable") {
    f.kind = FaultKind::kReenable;
  } else {
    f.kind = kind == "estop_press" ? FaultKind::kEstopPress : FaultKind::kEstopRelease;
  }
  return f;
}

}  // namespace

const char* fault_name(FaultKind k) {
  switch (k) {
    case FaultKind::kSensorDropout:
      return "sensor_dropout";
    case FaultKind::kNanRanges:
      return "nan_ranges";
    case FaultKind::kPoseJump:
      return "pose_jump";
    case FaultKind::kKidnap:
      return "kidnap";
    case FaultKind::kSetPose:
      return "set_pose";
    case FaultKind::kCanBusOff:
      return "can_bus_off";
    case FaultKind::kHeartbeatLoss:
      return "heartbeat_loss";
    case FaultKind::kEstopPress:
      return "estop_press";
    case FaultKind::kEstopRelease:
      return "estop_release";
    case FaultKind::kCommandSilence:
      return "command_silence";
    case FaultKind::kReenable:
      return "reenable";
  }
  return "?";
}

MissionConfig load_mission(const std::string& path, const std::string& world_override) {
  Reader top(load_file(path), path, "");
  Reader m = top.child("mission");
  top.finish();
  MissionConfig mc;
  mc.file = path;
  mc.name = m.string("name");
  const std::string robot = resolve(path, m.string("robot"));
  const std::string params = resolve(path, m.string("parameters"));
  const std::string world_key =
      m.has("world") ? resolve(path, m.string("world")) : (m.mark("world"), std::string());
  const std::string world = world_override.empty() ? world_key : world_override;
  mc.has_world = !world.empty();
  // The real robot: where it starts in its map frame, and the area its maps cover.
  if (m.has("start")) {
    if (mc.has_world) m.fail("start", "expected no start with a world (the world's robot.start)");
    const auto st = m.numbers<3>("start", -1e4, 1e4);
    mc.start = {st[0], st[1], st[2]};
  } else {
    m.mark("start");
    mc.start = {0.0, 0.0, 0.0};
  }
  if (m.has("area")) {
    if (mc.has_world) m.fail("area", "expected no area with a world (the world's extent is used)");
    const auto a = m.numbers<4>("area", -1e4, 1e4);
    if (a[2] - a[0] < 2.0 || a[3] - a[1] < 2.0 || (a[2] - a[0]) * (a[3] - a[1]) > 250000.0) {
      m.fail("area",
             "expected [min_x, min_y, max_x, max_y] at least 2 m each way, at most "
             "250000 m^2");
    }
    if (mc.start.x <= a[0] || mc.start.x >= a[2] || mc.start.y <= a[1] || mc.start.y >= a[3]) {
      m.fail("area", "expected the start inside the area");
    }
    for (int i = 0; i < 4; ++i) mc.area[i] = a[static_cast<std::size_t>(i)];
  } else {
    m.mark("area");
  }
  mc.duration_s = m.number("duration", 0.01, 1e6);
  mc.seed =
      static_cast<std::uint64_t>(m.integer("seed", 0, std::numeric_limits<std::int64_t>::max()));
  mc.speed = m.number("speed", 0.01, 5.0);
  if (m.has("navigate")) {
    mc.navigate = m.choice("navigate", {"goals", "route"}) == std::string("route")
                      ? MissionConfig::Navigate::kRoute
                      : MissionConfig::Navigate::kGoals;
  } else {
    m.mark("navigate");
  }
  if (m.has("map")) {
    mc.map_file = resolve(path, m.string("map"));
  } else {
    m.mark("map");
  }
  std::vector<std::array<double, 2>> goals;
  const bool own_goals = m.has("goals");
  if (own_goals) {
    const YAML::Node seq = m.sequence("goals", 1, 1000);
    for (std::size_t i = 0; i < seq.size(); ++i) {
      goals.push_back(read_xy(m, seq[i], "goals[" + std::to_string(i) + "]"));
    }
  } else {
    m.mark("goals");
  }
  mc.robot = read_robot(robot);
  if (mc.speed > mc.robot.base.limits.max_linear) {
    m.fail("speed", "expected at most the robot's max_speed (" +
                        fmt_num(mc.robot.base.limits.max_linear) + " m/s), got " +
                        fmt_num(mc.speed));
  }
  each(m, "faults", 1000,
       [&](Reader& r, std::size_t) { mc.faults.push_back(read_fault(r, mc.robot)); });
  m.finish();
  mc.params = read_params(params);
  if (!mc.has_world) {
    // The real robot: goals from the mission (none is fine: `strider ctl goal`), no route.
    if (mc.navigate != MissionConfig::Navigate::kGoals) {
      throw ConfigError(path +
                        ": mission.navigate: expected goals on a robot without a world "
                        "(a route is a world's)");
    }
    if (!mc.faults.empty()) {
      throw ConfigError(path +
                        ": mission.faults: expected none on a robot without a world "
                        "(faults are injected into simulated devices)");
    }
    mc.world.goals = goals;
    mc.world.start = mc.start;
    return mc;
  }
  mc.world = read_world(world);
  if (own_goals) mc.world.goals = goals;
  if (mc.navigate == MissionConfig::Navigate::kGoals && mc.world.goals.empty()) {
    throw ConfigError(world +
                      ": robot.goals: expected at least one goal (the mission navigates "
                      "to goals; set mission.navigate: route to follow the route)");
  }

  // The robot must start clear of the world's solids, and be put down clear of them.
  core::Arena arena("config");
  hal::sim::SimWorld sim;
  if (!sim.init(arena, mc.world.spec)) throw ConfigError(world + ": cannot build the world");
  auto require_clear = [&](const core::Pose2& at, const std::string& key, const char* what_pose) {
    std::size_t hit = 0;
    if (!sim.collides({at.x, at.y, at.yaw, 0.5 * mc.robot.base.length, 0.5 * mc.robot.base.width},
                      mc.robot.sim.collision_height, &hit)) {
      return;
    }
    const hal::sim::Solid& so = sim.solid(hit);
    const char* what = so.kind == hal::sim::Surface::kStair    ? "stairs"
                       : so.kind == hal::sim::Surface::kBox    ? "boxes"
                       : so.kind == hal::sim::Surface::kRecess ? "recesses"
                                                               : "walls";
    throw ConfigError(key + ": expected " + what_pose + " where the robot's footprint (" +
                      fmt_num(mc.robot.base.length) + " x " + fmt_num(mc.robot.base.width) +
                      " m) is clear, it overlaps " + what + "[" + std::to_string(so.item) + "]");
  };
  require_clear(mc.world.start, world + ": robot.start", "a start pose");
  for (std::size_t i = 0; i < mc.faults.size(); ++i) {
    const FaultConfig& f = mc.faults[i];
    if (f.kind != FaultKind::kKidnap && f.kind != FaultKind::kSetPose) continue;
    require_clear({f.jump[0], f.jump[1], f.jump[2]},
                  path + ": mission.faults[" + std::to_string(i) +
                      (f.kind == FaultKind::kKidnap ? "].to" : "].pose"),
                  "a pose");
  }
  return mc;
}

}  // namespace strider::app
