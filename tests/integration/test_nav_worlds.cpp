// Closed-loop navigation in every shipped world: the robot maps as it goes, plans to each of
// the world's goals and drives there through the CAN drive stack and the simulated drives,
// without touching anything (the simulation checks its footprint against the true solids).
// Each goal the true map makes reachable must be reached; a goal it does not must end in a
// reported failure. The occupancy map is scored against the world's truth.
#include <gtest/gtest.h>
#include <stdlib.h>
#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "strider/app/config.hpp"
#include "strider/app/runtime.hpp"

namespace strider::app {
namespace {

namespace fs = std::filesystem;

struct Case {
  const char* mission;
  const char* world;  // nullptr: the mission's own
};

MissionConfig load(const Case& c) {
  return load_mission(std::string(STRIDER_SOURCE_DIR) + "/config/missions/" + c.mission,
                      c.world != nullptr
                          ? std::string(STRIDER_SOURCE_DIR) + "/config/worlds/" + c.world
                          : std::string());
}

YAML::Node run(MissionConfig mission) {
  Runtime runtime(std::move(mission));
  ErrorText err;
  EXPECT_TRUE(runtime.init(1, RunMode::kLockstep, err)) << err.text;
  RunOptions options;
  options.duration_s = 600.0;
  options.seed = 1;
  options.progress = false;
  const RunSummary summary = runtime.run(options);
  char tmpl[] = "/tmp/strider_nav_XXXXXX";
  const fs::path dir = mkdtemp(tmpl);
  const std::string path = (dir / "report.json").string();
  EXPECT_TRUE(runtime.write_report(path, options, summary, err)) << err.text;
  YAML::Node report = YAML::LoadFile(path);
  fs::remove_all(dir);
  return report;
}

class NavWorld : public ::testing::TestWithParam<Case> {};

TEST_P(NavWorld, ReachesEveryReachableGoalWithoutACollision) {
  const YAML::Node r = run(load(GetParam()));
  const YAML::Node m = r["mission"];
  EXPECT_TRUE(m["completed"].as<bool>()) << "every goal settled before the time limit";
  EXPECT_EQ(m["collisions"].as<int>(), 0);
  const YAML::Node n = r["navigation"];
  ASSERT_EQ(n["mode"].as<std::string>(), "goals");
  ASSERT_GE(n["goals"].size(), 1U);
  for (const auto& g : n["goals"]) {
    const std::string where = g["x"].as<std::string>() + "," + g["y"].as<std::string>();
    if (g["truth_reachable"].as<bool>()) {
      EXPECT_EQ(g["outcome"].as<std::string>(), "reached") << where << ": " << g["reason"];
      EXPECT_GT(g["path_length_m"].as<double>(), 0.0);
    } else {
      EXPECT_EQ(g["outcome"].as<std::string>(), "infeasible") << where;
      EXPECT_FALSE(g["reason"].as<std::string>().empty());
    }
    EXPECT_LE(g["recoveries"].as<int>(), 6) << where;  // navigation.recovery.max_recoveries
  }
  const YAML::Node map = n["map"];
  std::printf("%s: completeness %.3f accuracy %.3f occupied_iou %.3f\n",
              r["world"]["name"].as<std::string>().c_str(), map["completeness"].as<double>(),
              map["accuracy"].as<double>(), map["occupied_iou"].as<double>());
  EXPECT_GT(map["accuracy"].as<double>(), 0.9);
  EXPECT_GT(map["completeness"].as<double>(), 0.2);
  EXPECT_GT(map["occupied_iou"].as<double>(), 0.2);
  EXPECT_EQ(map["samples_dropped"].as<int>(), 0);
  // The whole run on the estimated pose (SLAM on the horizontal lidar, seeded by the wheels
  // and the gyro with the robot file's odometry errors), scored against the true trajectory.
  const YAML::Node loc = r["localization"];
  ASSERT_EQ(loc["source"].as<std::string>(), "slam");
  const YAML::Node e = loc["error"];
  std::printf(
      "%s: localization ATE rmse %.4f m max %.4f m yaw %.3f deg (odometry alone %.4f m), "
      "RPE/1 m %.4f m, %.3f ms per scan, %d loop closures\n",
      r["world"]["name"].as<std::string>().c_str(), e["ate_rmse_m"].as<double>(),
      e["ate_max_m"].as<double>(), e["yaw_rmse_deg"].as<double>(),
      loc["odometry_error"]["ate_rmse_m"].as<double>(), e["rpe_1m_trans_m"].as<double>(),
      loc["ms_per_scan"].as<double>(), loc["loop_closures"].as<int>());
  EXPECT_GT(e["samples"].as<int>(), 100);
  EXPECT_LE(e["ate_rmse_m"].as<double>(), 0.05);
  EXPECT_GT(loc["match_rate"].as<double>(), 0.95);
  EXPECT_EQ(loc["queue_full"].as<int>(), 0);
}

INSTANTIATE_TEST_SUITE_P(
    Worlds, NavWorld,
    ::testing::Values(Case{"office.yaml", "angled.yaml"}, Case{"office.yaml", "basement.yaml"},
                      Case{"office.yaml", "hall.yaml"}, Case{"office.yaml", "junction.yaml"},
                      Case{"office.yaml", "office.yaml"}, Case{"office.yaml", "skew.yaml"},
                      Case{"office.yaml", "stairwell.yaml"}, Case{"office.yaml", "steps.yaml"}),
    [](const ::testing::TestParamInfo<Case>& param) {
      const std::string name = param.param.world;
      return name.substr(0, name.find('.'));
    });

// The unreachable goal is reported with its reason, and the mission goes on to the next.
TEST(NavWorld, AGoalInsideACabinetIsInfeasibleAndTheNextIsReached) {
  const YAML::Node r = run(load({"office_unreachable.yaml", nullptr}));
  EXPECT_EQ(r["mission"]["collisions"].as<int>(), 0);
  const YAML::Node g = r["navigation"]["goals"];
  ASSERT_EQ(g.size(), 2U);
  EXPECT_FALSE(g[0]["truth_reachable"].as<bool>());
  EXPECT_EQ(g[0]["outcome"].as<std::string>(), "infeasible");
  EXPECT_EQ(g[0]["reason"].as<std::string>(), "goal in an obstacle");
  EXPECT_EQ(g[1]["outcome"].as<std::string>(), "reached");
  bool logged = false;
  for (const auto& e : r["events"]) {
    logged = logged || e["event"].as<std::string>() == "goal_infeasible";
  }
  EXPECT_TRUE(logged);
}

// Perception back-pressure: with chunk building starved (a few fits per cycle) and the robot
// at its top speed, chunks fall behind; the robot slows to the configured share, is restored
// once they are built, and still reaches its goal.
TEST(NavBackpressure, TheRobotSlowsWhilePerceptionTrailsAndIsRestoredAfter) {
  MissionConfig m = load({"office.yaml", nullptr});
  m.speed = m.robot.base.limits.max_linear;
  m.params.navigation.backpressure_chunks = 2;
  m.params.streaming.chunk_step.max_fits = 100;
  m.params.streaming.chunk_step.max_refill_points = 3000;
  const YAML::Node r = run(std::move(m));
  const YAML::Node b = r["navigation"]["backpressure"];
  EXPECT_GE(b["slowdowns"].as<int>(), 1);
  EXPECT_GT(b["slowed_s"].as<double>(), 1.0);
  EXPECT_GT(b["max_queued"].as<int>(), 2);
  int slowed = 0, restored = 0;
  for (const auto& e : r["events"]) {
    slowed += e["event"].as<std::string>() == "slowed_for_perception" ? 1 : 0;
    restored += e["event"].as<std::string>() == "speed_restored" ? 1 : 0;
  }
  EXPECT_EQ(slowed, b["slowdowns"].as<int>());
  EXPECT_GE(restored, 1) << b << " duration " << r["mission"]["duration_s"];
  EXPECT_EQ(r["navigation"]["goals"][0]["outcome"].as<std::string>(), "reached");
  EXPECT_EQ(r["mission"]["collisions"].as<int>(), 0);
}

}  // namespace
}  // namespace strider::app
