// The operator's control socket (robot/control) and the real robot's start-up refusals: the
// request parser against malformed input, the socket's permissions, its refusal to take a
// path another robot serves, and `strider run` on a linux robot file naming a missing device,
// a CAN interface that is not there and a socket path that cannot be created.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "control.hpp"
#include "ctl.hpp"
#include "strider/app/cli.hpp"
#include "tasks.hpp"

namespace strider::app {
namespace {

struct Port {
  core::Arena arena{"control"};
  DriveTask drive{nav::VelocityLimits{}};
  HealthTask health;
  core::SeqLock<GoalStatus> goals;
  ControlPort port;
  Port() {
    EXPECT_TRUE(port.init(arena, 2));
    port.drive = &drive;
    port.drive_status = &drive.status_out;
    port.sensor_status = &health.status_out;
    port.goal_status = &goals;
  }
  std::string ask(const std::string& line) {
    char reply[kControlReplyMax];
    const std::size_t n = handle_request(port, line.data(), line.size(), reply, sizeof reply);
    return {reply, n};
  }
};

TEST(Control, GoalsAndCancelGoThroughTheRing) {
  Port p;
  EXPECT_EQ(p.ask("goal 1.5 -2 0.25"), "goal queued x=1.500 y=-2.000 yaw=0.250\nok\n");
  EXPECT_EQ(p.ask("cancel"), "cancel queued\nok\n");
  GoalRequest r;
  ASSERT_TRUE(p.port.goals.try_pop(r));
  EXPECT_EQ(r.x, 1.5);
  EXPECT_EQ(r.y, -2.0);
  EXPECT_EQ(r.yaw, 0.25);
  EXPECT_EQ(r.cancel, 0);
  ASSERT_TRUE(p.port.goals.try_pop(r));
  EXPECT_EQ(r.cancel, 1);
  EXPECT_EQ(p.port.malformed.load(), 0U);
}

TEST(Control, MalformedRequestsGetAnErrorAndChangeNothing) {
  Port p;
  const std::string bad[] = {"",
                             "   ",
                             "goal",
                             "goal 1 2",
                             "goal 1 2 3 4",
                             "goal x 2 0",
                             "goal 1 2 nan",
                             "goal 1e9 0 0",
                             "goal 1 2 7",
                             "enable now",
                             "status please",
                             "launch",
                             std::string("goal 1\0 2 0", 11),
                             "goal \x01 2 0",
                             std::string(300, 'a'),
                             "\xff\xfe",
                             "stop stop"};
  for (const std::string& b : bad) {
    const std::string r = p.ask(b);
    EXPECT_EQ(r.rfind("error: ", 0), 0U) << "request '" << b << "' got '" << r << "'";
  }
  EXPECT_EQ(p.port.malformed.load(), std::size(bad));
  GoalRequest r;
  EXPECT_FALSE(p.port.goals.try_pop(r));  // nothing reached the planner
  // The drive saw no request either: its chain never leaves its first state.
  EXPECT_EQ(p.drive.status_out.load().enables, 0U);
}

TEST(Control, AFullQueueAndRouteModeRefuse) {
  Port p;
  (void)p.ask("goal 1 0 0");
  (void)p.ask("goal 2 0 0");
  EXPECT_EQ(p.ask("goal 3 0 0").rfind("error: too many requests", 0), 0U);
  p.port.goal_status = nullptr;  // route mode
  EXPECT_EQ(p.ask("goal 3 0 0").rfind("error: this mission follows a route", 0), 0U);
  EXPECT_EQ(p.port.refused.load(), 2U);
}

// The operator's pose for a robot on a prior map: the newest posted one reaches the localizer,
// once; without a prior map it is refused, and malformed ones change nothing.
TEST(Control, APoseReachesTheLocalizerOnlyOnAPriorMap) {
  Port p;
  EXPECT_EQ(p.ask("pose 1 2 0.5").rfind("error: no prior map", 0), 0U);
  PoseMailbox box;
  p.port.pose = &box;
  PoseRequest r;
  EXPECT_FALSE(box.take(r));
  for (const char* bad : {"pose", "pose 1 2", "pose 1 2 nan", "pose 1e9 0 0", "pose 1 2 7"}) {
    EXPECT_EQ(p.ask(bad).rfind("error: ", 0), 0U) << bad;
  }
  EXPECT_FALSE(box.take(r));
  const std::string reply = p.ask("pose 8.2 -0.4 0.1");
  EXPECT_EQ(reply.rfind("pose set x=8.200 y=-0.400 yaw=0.100", 0), 0U) << reply;
  EXPECT_EQ(reply.substr(reply.size() - 3), "ok\n");
  (void)p.ask("pose 9 -0.5 0");  // the newest wins
  ASSERT_TRUE(box.take(r));
  EXPECT_EQ(r.x, 9.0);
  EXPECT_EQ(r.y, -0.5);
  EXPECT_EQ(r.yaw, 0.0);
  EXPECT_FALSE(box.take(r)) << "taken once";
  EXPECT_EQ(p.port.refused.load(), 1U);
  GoalRequest g;
  EXPECT_FALSE(p.port.goals.try_pop(g)) << "a pose is not a goal";
}

TEST(Control, StatusNamesEveryDeviceAndTheChain) {
  Port p;
  const core::TimeNs stamp = 5;
  p.health.watch("horizontal_lidar", &stamp, core::from_ms(100));
  p.health.watch("imu", &stamp, core::from_ms(100));
  p.health.run(core::from_ms(10));
  DriveStatus d;
  d.axes = 2;
  d.node[0] = 1;
  d.node[1] = 2;
  d.phase[0] = static_cast<std::uint8_t>(hal::AxisPhase::kOperational);
  d.phase[1] = static_cast<std::uint8_t>(hal::AxisPhase::kLost);
  p.drive.status_out.store(d);
  const std::string r = p.ask("status");
  for (const char* want :
       {"safety state=waiting", "estop=pressed", "drive node=1 phase=operational",
        "drive node=2 phase=lost", "sensor horizontal_lidar age_s=0.010", "sensor imu age_s=0.010",
        "goals total=0", "\nok\n"}) {
    EXPECT_NE(r.find(want), std::string::npos) << want << " in\n" << r;
  }
}

std::string temp_dir() {
  char tmpl[] = "/tmp/strider-control.XXXXXX";
  return ::mkdtemp(tmpl);
}

TEST(Control, SocketIsOwnerAndGroupOnlyAndNotTakenTwice) {
  Port p;
  const std::string dir = temp_dir();
  const std::string path = dir + "/control.sock";
  ErrorText error;
  ControlServer server;
  ASSERT_TRUE(server.open(path, "", error)) << error.text;
  struct stat st {};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_TRUE(S_ISSOCK(st.st_mode));
  EXPECT_EQ(st.st_mode & 0777, 0660U);
  server.start(p.port);
  // The client end to end.
  std::FILE* out = std::tmpfile();
  std::FILE* err = std::tmpfile();
  const char* argv[] = {path.c_str(), "status"};
  EXPECT_EQ(cmd_ctl(2, argv, out, err), 0);
  const char* bad[] = {path.c_str(), "goal", "1"};
  EXPECT_EQ(cmd_ctl(3, bad, out, err), 1);
  std::fclose(out);
  std::fclose(err);
  // A second robot on the same path is refused while the first serves it.
  ControlServer second;
  EXPECT_FALSE(second.open(path, "", error));
  EXPECT_NE(std::string(error.text).find("another process serves it"), std::string::npos)
      << error.text;
  server.stop();
  EXPECT_NE(::access(path.c_str(), F_OK), 0);  // removed on stop
  // A stale socket file (a robot that died) is replaced; a plain file is not touched.
  {
    std::ofstream(dir + "/plain") << "x";
    ControlServer third;
    EXPECT_FALSE(third.open(dir + "/plain", "", error));
    EXPECT_NE(std::string(error.text).find("not a socket"), std::string::npos) << error.text;
  }
  std::filesystem::remove_all(dir);
}

// ---------------------------------------------------------------------------- start-up

struct CliRun {
  int rc = 0;
  std::string out, err;
};

CliRun run_mission(const std::string& mission) {
  std::FILE* out = std::tmpfile();
  std::FILE* err = std::tmpfile();
  const std::string dir = temp_dir();
  const char* argv[] = {"strider", "run",       "--config", mission.c_str(),
                        "--out",   dir.c_str(), "--quiet"};
  CliRun r;
  r.rc = cli_main(7, argv, out, err);
  for (auto [f, s] : {std::pair{out, &r.out}, std::pair{err, &r.err}}) {
    std::rewind(f);
    char buf[4096];
    std::size_t n = 0;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) s->append(buf, n);
    std::fclose(f);
  }
  std::filesystem::remove_all(dir);
  return r;
}

// The shipped robot file with its devices replaced: `edits` are (from, to) text substitutions.
std::string robot_mission(const std::string& dir,
                          std::initializer_list<std::pair<std::string, std::string>> edits) {
  std::ifstream in(std::string(STRIDER_SOURCE_DIR) + "/config/robot/p3at_linux.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string robot = ss.str();
  for (const auto& [from, to] : edits) {
    const std::size_t at = robot.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) robot.replace(at, from.size(), to);
  }
  std::ofstream(dir + "/robot.yaml") << robot;
  std::ofstream(dir + "/mission.yaml")
      << "mission:\n  name: startup\n  robot: robot.yaml\n  parameters: " << STRIDER_SOURCE_DIR
      << "/config/default.yaml\n  duration: 5\n  seed: 1\n  speed: 0.3\n  navigate: goals\n";
  return dir + "/mission.yaml";
}

TEST(RobotStartup, AMissingDeviceNodeIsNamedAndNothingStarts) {
  const std::string dir = temp_dir();
  const std::string m = robot_mission(
      dir, {{"    socket: /run/strider/control.sock", "    socket: " + dir + "/c.sock"},
            {"device: /dev/serial/by-id/usb-Hokuyo_Data_Flex_for_USB_URG-Series_USB_Driver-if00",
             "device: " + dir + "/ttyACM9"}});
  const CliRun r = run_mission(m);
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("sensors.coronal_lidar.device: " + dir + "/ttyACM9"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("no such device node"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;  // one line
  EXPECT_NE(::access((dir + "/c.sock").c_str(), F_OK), 0);              // cleaned up
  std::filesystem::remove_all(dir);
}

// The test bed's robot (a Hokuyo and an IMU on ttys, simulated lines) on files that exist.
std::string bench_mission(const std::string& dir, const std::string& iface,
                          const std::string& socket) {
  std::ifstream in(std::string(STRIDER_SOURCE_DIR) + "/tests/target/robot_linux.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string robot = ss.str();
  std::ofstream(dir + "/tty") << "";
  const std::pair<std::string, std::string> subs[] = {{"@SCIP_TTY@", dir + "/tty"},
                                                      {"@IMU_TTY@", dir + "/tty"},
                                                      {"@SOCKET@", socket},
                                                      {"@ESTOP_BACKEND@", "sim"},
                                                      {"interface: vcan0", "interface: " + iface}};
  for (const auto& [from, to] : subs) {
    for (std::size_t at = robot.find(from); at != std::string::npos; at = robot.find(from, at)) {
      robot.replace(at, from.size(), to);
      at += to.size();
    }
  }
  std::ofstream(dir + "/robot.yaml") << robot;
  std::ofstream(dir + "/mission.yaml")
      << "mission:\n  name: startup\n  robot: robot.yaml\n  parameters: " << STRIDER_SOURCE_DIR
      << "/config/default.yaml\n  duration: 5\n  seed: 1\n  speed: 0.3\n  navigate: goals\n";
  return dir + "/mission.yaml";
}

TEST(RobotStartup, AMissingCanInterfaceIsNamed) {
  const std::string dir = temp_dir();
  const CliRun r = run_mission(bench_mission(dir, "nocan9", dir + "/c.sock"));
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("start-up failed: CAN interface nocan9: "), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  std::filesystem::remove_all(dir);
}

TEST(RobotStartup, ASocketPathThatCannotBeCreatedIsNamed) {
  const std::string dir = temp_dir();
  const CliRun r = run_mission(bench_mission(dir, "vcan0", dir + "/none/c.sock"));
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("control socket " + dir + "/none/c.sock: cannot create it"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;  // before any device
  std::filesystem::remove_all(dir);
}

// A mission without a world takes no route and no faults: said at load, exit 2.
TEST(RobotStartup, ARealRobotMissionRefusesSimulationKeys) {
  const std::string dir = temp_dir();
  const std::string m = bench_mission(dir, "vcan0", dir + "/c.sock");
  std::ofstream(m, std::ios::app) << "  area: [-0.5, -1, 1, 1]\n";
  CliRun r = run_mission(m);
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("mission.area: expected [min_x, min_y, max_x, max_y] at least 2 m"),
            std::string::npos)
      << r.err;
  std::ofstream(m) << "mission:\n  name: x\n  robot: robot.yaml\n  parameters: "
                   << STRIDER_SOURCE_DIR
                   << "/config/default.yaml\n  duration: 5\n  seed: 1\n  speed: 0.3\n"
                      "  navigate: route\n";
  r = run_mission(m);
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("mission.navigate: expected goals on a robot without a world"),
            std::string::npos)
      << r.err;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace strider::app
