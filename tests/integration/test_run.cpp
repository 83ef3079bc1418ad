// The default mission end to end in-process: report contents and seed determinism.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "strider/app/config.hpp"
#include "strider/app/runtime.hpp"

namespace strider::app {
namespace {

namespace fs = std::filesystem;

struct Trace : TaskObserver {
  std::vector<std::pair<std::size_t, TimeNs>> runs;
  void on_run(std::size_t task, TimeNs activation, TimeNs) override {
    runs.emplace_back(task, activation);
  }
};

struct RunOutput {
  YAML::Node report;
  std::vector<std::pair<std::size_t, TimeNs>> trace;
};

RunOutput run_mission(std::uint64_t seed, double seconds, const char* file = "office.yaml",
                      const char* world = nullptr) {
  MissionConfig mission = load_mission(
      std::string(STRIDER_SOURCE_DIR) + "/config/missions/" + file,
      world != nullptr ? std::string(STRIDER_SOURCE_DIR) + "/" + world : std::string());
  Runtime runtime(std::move(mission));
  ErrorText err;
  EXPECT_TRUE(runtime.init(seed, RunMode::kLockstep, err)) << err.text;
  Trace trace;
  runtime.scheduler().set_observer(&trace);
  RunOptions options;
  options.duration_s = seconds;
  options.seed = seed;
  options.progress = false;
  const RunSummary summary = runtime.run(options);
  char tmpl[] = "/tmp/strider_run_XXXXXX";
  const fs::path dir = mkdtemp(tmpl);
  const std::string path = (dir / "report.json").string();
  EXPECT_TRUE(runtime.write_report(path, options, summary, err)) << err.text;
  RunOutput out{YAML::LoadFile(path), std::move(trace.runs)};
  fs::remove_all(dir);
  return out;
}

TEST(Run, DefaultMissionReport) {
  const RunOutput r = run_mission(3, 2.0);
  const YAML::Node& rep = r.report;
  EXPECT_EQ(rep["mission"]["name"].as<std::string>(), "office");
  EXPECT_FALSE(rep["mission"]["completed"].as<bool>());  // 2 s is not the whole route
  EXPECT_DOUBLE_EQ(rep["mission"]["duration_s"].as<double>(), 2.0);
  EXPECT_EQ(rep["world"]["name"].as<std::string>(), "office-l");
  EXPECT_GE(rep["world"]["doors"].as<int>(), 4);
  EXPECT_TRUE(rep["detections"]["doors"].IsSequence());
  EXPECT_TRUE(rep["detections"]["stairs"].IsSequence());
  EXPECT_TRUE(rep["faults"].IsSequence());
  EXPECT_EQ(rep["faults"].size(), 0U);
  EXPECT_GE(rep["trajectory"].size(), 1U);
  EXPECT_EQ(rep["trajectory"][0].size(), 3U);
  // The drives came up over CANopen and the robot started to move within the 2 s.
  const YAML::Node drives = rep["can"]["drives"];
  ASSERT_EQ(drives.size(), 4U);
  for (const auto& d : drives) EXPECT_EQ(d["phase"].as<std::string>(), "operational");
  EXPECT_EQ(rep["can"]["canopen"]["sdo_aborts"].as<int>(), 0);
  EXPECT_GT(rep["mission"]["distance_m"].as<double>(), 0.1);
  EXPECT_GT(rep["realtime_factor"].as<double>(), 0.0);
  EXPECT_EQ(rep["scheduler"]["mode"].as<std::string>(), "lockstep");
  const YAML::Node tasks = rep["scheduler"]["tasks"];
  ASSERT_TRUE(tasks.IsSequence());
  ASSERT_EQ(tasks.size(), 16U);  // with the planning group's, stair_vision and localization's
  for (const auto& t : tasks) {
    const std::string name = t["name"].as<std::string>();
    EXPECT_GT(t["runs"].as<std::uint64_t>(), 0U) << name;
    EXPECT_GT(t["rate_hz"].as<double>(), 0.0) << name;
    EXPECT_GE(t["max_us"].as<double>(), t["avg_us"].as<double>()) << name;
    EXPECT_TRUE(t["group"].IsScalar());
    EXPECT_TRUE(t["overruns"].IsScalar());
    EXPECT_TRUE(t["slips"].IsScalar());
  }
  // The cost per simulated second: the simulator's rendering (inside the sensor tasks' reads)
  // and the plant apart from the robot's own work, which is the tasks' less that rendering.
  const YAML::Node cost = rep["scheduler"]["cost"];
  const YAML::Node sim = cost["simulator"];
  for (const char* k :
       {"scanners_ms_per_s", "spinning_lidar_ms_per_s", "rgbd_ms_per_s", "plant_ms_per_s"}) {
    EXPECT_GT(sim[k].as<double>(), 0.0) << k;
  }
  const double rendering = sim["scanners_ms_per_s"].as<double>() +
                           sim["spinning_lidar_ms_per_s"].as<double>() +
                           sim["rgbd_ms_per_s"].as<double>();
  // (the report prints six significant digits; emulated builds reach 1000 ms/s and more)
  const auto digits = [](double v) { return 1e-5 * std::fabs(v) + 1e-3; };
  EXPECT_NEAR(cost["robot_ms_per_s"].as<double>(), cost["tasks_ms_per_s"].as<double>() - rendering,
              digits(cost["tasks_ms_per_s"].as<double>()));
  EXPECT_NEAR(cost["simulator_ms_per_s"].as<double>(),
              rendering + sim["plant_ms_per_s"].as<double>(),
              digits(cost["simulator_ms_per_s"].as<double>()));
  double own = 0.0;
  for (const auto& t : tasks) {
    EXPECT_LE(t["robot_ms_per_s"].as<double>(), t["ms_per_s"].as<double>() + 1e-9);
    own += t["robot_ms_per_s"].as<double>();
  }
  EXPECT_NEAR(own, cost["robot_ms_per_s"].as<double>(), 1e-3 * own + 1e-2);
  EXPECT_FALSE(cost["worst_task"].as<std::string>().empty());
  // 2 s at 200 Hz.
  EXPECT_EQ(tasks[0]["name"].as<std::string>(), "imu");
  EXPECT_EQ(tasks[0]["runs"].as<std::uint64_t>(), 400U);
  EXPECT_GT(rep["memory"]["total_bytes"].as<std::uint64_t>(), 0U);
  EXPECT_GT(rep["memory"]["modules"]["perception"].as<std::uint64_t>(), 0U);
  EXPECT_EQ(rep["memory"]["refused_after_start"].as<std::uint64_t>(), 0U);
  // The sensors produced data at their rates: 40 Hz scanners, a 10 Hz spinning lidar.
  EXPECT_NEAR(rep["sensors"]["coronal_lidar"]["scans"].as<double>(), 80.0, 1.0);
  EXPECT_NEAR(rep["sensors"]["spinning_lidar"]["sweeps"].as<double>(), 20.0, 1.0);
  EXPECT_GT(rep["sensors"]["rgbd"]["frames"].as<std::uint64_t>(), 50U);
  EXPECT_EQ(rep["sensors"]["stale_checks"]["coronal_lidar"].as<std::uint64_t>(), 0U);
  EXPECT_FALSE(rep["safety"]["estop_pressed"].as<bool>());
  EXPECT_TRUE(rep["safety"]["motor_enable"].as<bool>());
}

std::string dump(const YAML::Node& n) {
  YAML::Emitter e;
  e << n;
  return e.c_str();
}

// Everything but the host's timing is bit-identical for a seed: the schedule, the path, the
// events, every sensor and CAN counter; another seed gives other noise and another path.
TEST(Run, SameSeedSameRunOtherSeedOtherNoise) {
  const RunOutput a = run_mission(11, 12.0);
  const RunOutput b = run_mission(11, 12.0);
  const RunOutput c = run_mission(12, 12.0);
  EXPECT_EQ(a.trace, b.trace);
  EXPECT_GT(a.trace.size(), 3000U);
  for (const char* key :
       {"sensors", "trajectory", "events", "can", "safety", "mission", "perception"}) {
    EXPECT_EQ(dump(a.report[key]), dump(b.report[key])) << key;
  }
  EXPECT_NE(dump(a.report["sensors"]), dump(c.report["sensors"]));
  EXPECT_NE(dump(a.report["trajectory"]), dump(c.report["trajectory"]));
}

// The whole fixed-route mission: the route is followed to its end without touching anything.
TEST(Run, OfficeRouteMissionCompletes) {
  const RunOutput r = run_mission(1, 180.0, "office_route.yaml");
  const YAML::Node m = r.report["mission"];
  EXPECT_TRUE(m["completed"].as<bool>());
  EXPECT_EQ(m["collisions"].as<int>(), 0);
  EXPECT_EQ(m["goals_reached"].as<int>(), m["goals_total"].as<int>());
  EXPECT_NEAR(m["distance_m"].as<double>(), m["route_length_m"].as<double>(), 1.5);
  EXPECT_LT(m["duration_s"].as<double>(), 120.0);
  // A true pose at least every 0.25 m travelled.
  const YAML::Node t = r.report["trajectory"];
  for (std::size_t i = 1; i < t.size(); ++i) {
    const double d = std::hypot(t[i][0].as<double>() - t[i - 1][0].as<double>(),
                                t[i][1].as<double>() - t[i - 1][1].as<double>());
    ASSERT_LE(d, 0.25) << i;
  }
  for (const auto& c : r.report["safety"]["stops"]) EXPECT_EQ(c.second.as<int>(), 0) << c.first;
  EXPECT_EQ(r.report["safety"]["enables"].as<int>(), 1);
  // Wheel odometry from the encoders at the control rate (50 Hz) follows the true distance.
  const double dist = r.report["mission"]["distance_m"].as<double>();
  EXPECT_NEAR(r.report["safety"]["odometry_distance_m"].as<double>(), dist, 0.02 * dist + 0.05);
  EXPECT_GE(r.report["safety"]["odometry_updates"].as<double>(),
            45.0 * r.report["mission"]["duration_s"].as<double>());
  // The streaming architecture ran the whole way: the ring wrapped, nothing was dropped, the
  // rolling grid followed the path in chunks 2 m apart and reused what it had fitted.
  const YAML::Node pc = r.report["perception"];
  EXPECT_LE(pc["memory_bytes"].as<std::uint64_t>(), 200'000'000U);
  EXPECT_EQ(pc["point_ring"]["points"].as<std::uint64_t>(),
            pc["point_ring"]["capacity"].as<std::uint64_t>());
  EXPECT_GT(pc["point_ring"]["evicted"].as<std::uint64_t>(), 0U);
  EXPECT_EQ(pc["point_ring"]["outside_extent"].as<std::uint64_t>(), 0U);
  EXPECT_EQ(pc["point_ring"]["pool_drops"].as<std::uint64_t>(), 0U);
  EXPECT_EQ(pc["rolling_grid"]["inventory_exhausted"].as<std::uint64_t>(), 0U);
  const double route = m["route_length_m"].as<double>();
  EXPECT_GE(pc["chunks"]["count"].as<double>(), std::floor((route - 5.66) / 2.0));
  EXPECT_EQ(pc["rolling_grid"]["rebuilds"].as<std::uint64_t>(), 0U);
  // Fits per chunk stay well below the occupied voxels times the chunks (reuse).
  EXPECT_LT(
      pc["rolling_grid"]["fits"].as<double>(),
      0.8 * pc["chunks"]["count"].as<double>() * pc["rolling_grid"]["nodes_peak"].as<double>());
  // Scans taken while the robot stood (start-up) were not kept.
  EXPECT_GT(r.report["sensors"]["coronal_lidar"]["still_scans"].as<std::uint64_t>(), 0U);
  EXPECT_GT(r.report["sensors"]["coronal_lidar"]["kept_scans"].as<std::uint64_t>(), 1000U);
  // Chunks are built in work-bounded steps over several cycles, not in one long one.
  EXPECT_GE(pc["chunks"]["last"]["steps"].as<int>(), 2);
}

// End to end on a small world: both doors are found where they are and the recess is not a
// door; the flight is found once; the points of both carry their labels; the robot's stop at
// the goal flushed the chunks it had not built yet.
TEST(Run, SmallWorldDoorsAndStairsAreFoundWhereTheyAre) {
  const RunOutput r =
      run_mission(2, 120.0, "office.yaml", "tests/integration/worlds/doors_small.yaml");
  ASSERT_TRUE(r.report["mission"]["completed"].as<bool>());
  const YAML::Node doors = r.report["detections"]["doors"];
  ASSERT_EQ(doors.size(), 2U);
  const double truth[2][3] = {{3.0, 1.5, 0.9}, {5.5, -1.5, 1.0}};
  for (const auto& t : truth) {
    int hits = 0;
    for (const auto& d : doors) {
      const double along = std::fabs(d["x"].as<double>() - t[0]);
      const double across = std::fabs(d["y"].as<double>() - t[1]);
      if (along < 0.1 && across < 0.2) {
        ++hits;
        EXPECT_NEAR(d["width"].as<double>(), t[2], 0.15);
        EXPECT_LT(std::fabs(std::sin(d["yaw"].as<double>())), 0.05);  // along the wall (x)
      }
    }
    EXPECT_EQ(hits, 1) << "door at " << t[0] << ", " << t[1];
  }
  const YAML::Node stairs = r.report["detections"]["stairs"];
  ASSERT_EQ(stairs.size(), 1U);
  // Footprint x 8.2 .. 9.88, y -1.15 .. -0.25; rising along +x.
  EXPECT_GT(stairs[0]["x"].as<double>(), 8.2);
  EXPECT_LT(stairs[0]["x"].as<double>(), 9.9);
  EXPECT_NEAR(stairs[0]["y"].as<double>(), -0.7, 0.25);
  EXPECT_LT(std::fabs(stairs[0]["yaw"].as<double>()), 0.1);
  EXPECT_GE(stairs[0]["steps"].as<int>(), 5);
  const YAML::Node st = r.report["perception"]["structures"];
  EXPECT_GT(st["labelled_points"].as<std::uint64_t>(), 1000U);
  EXPECT_EQ(st["label_jobs_dropped"].as<std::uint64_t>(), 0U);
  EXPECT_GE(r.report["perception"]["chunks"]["flushed"].as<std::uint64_t>(), 1U);
  EXPECT_EQ(r.report["perception"]["chunks"]["queue"].as<std::uint64_t>(), 0U);
}

YAML::Node find_fault(const YAML::Node& faults, const std::string& kind) {
  for (const auto& f : faults) {
    if (f["kind"].as<std::string>() == kind) return f;
  }
  return YAML::Node();
}

// Every kind of fault, at its scheduled time, noticed by the system, which stops the robot
// safely where it must and carries on after: the mission still completes. Latched stops
// (bus-off, heartbeat loss, e-stop) quick-stop the drives and resume only on the operator's
// re-enable, which is refused while the cause is present; soft stops (a stale sensor, a
// command timeout) decelerate and resume on their own.
TEST(Run, FaultsAreInjectedDetectedAndSurvived) {
  const RunOutput r = run_mission(7, 240.0, "office_faults.yaml");
  const YAML::Node faults = r.report["faults"];
  ASSERT_EQ(faults.size(), 12U);
  for (const auto& f : faults) {
    const std::string kind = f["kind"].as<std::string>();
    SCOPED_TRACE(kind + " at " + f["at_s"].as<std::string>());
    EXPECT_TRUE(f["injected"].as<bool>());
    ASSERT_TRUE(f["detected"].as<bool>()) << f["reaction"].as<std::string>();
    const double at = f["at_s"].as<double>(), detected = f["detected_s"].as<double>();
    EXPECT_GE(detected, at);
    EXPECT_LT(detected, at + 0.6);  // within the slowest watchdog (heartbeat 350 ms + cycle)
    const bool latched = kind == "can_bus_off" || kind == "heartbeat_loss" || kind == "estop_press";
    const bool soft = kind == "sensor_dropout" || kind == "nan_ranges" || kind == "command_silence";
    if (latched || soft) {
      const char* key = latched ? "safe_stop_s" : "soft_stop_s";
      ASSERT_TRUE(f[key]) << kind;
      EXPECT_FALSE(f[latched ? "soft_stop_s" : "safe_stop_s"]);
      EXPECT_LT(f[key].as<double>(), at + 0.6);
      ASSERT_TRUE(f["at_rest_s"]) << kind;
      EXPECT_LT(f["at_rest_s"].as<double>(), at + 2.5);  // 0.3 m/s braked at the limits
      ASSERT_TRUE(f["resumed_s"]) << kind;
    }
    if (latched) {
      // Only the operator's enable brings it back, never the cause clearing by itself.
      const double resumed = f["resumed_s"].as<double>();
      bool by_enable = false;
      for (const auto& g : faults) {
        if (g["kind"].as<std::string>() == "reenable" &&
            std::fabs(g["at_s"].as<double>() - resumed) < 0.05 &&
            g["reaction"].as<std::string>().rfind("enable accepted", 0) == 0) {
          by_enable = true;
        }
      }
      EXPECT_TRUE(by_enable) << "resumed at " << resumed;
    }
    if (kind == "pose_jump") {
      EXPECT_FALSE(f["resumed_s"]);  // it never stopped the robot
    }
  }
  EXPECT_EQ(find_fault(faults, "estop_press")["stop_cause"].as<std::string>(), "e-stop");
  EXPECT_EQ(find_fault(faults, "heartbeat_loss")["stop_cause"].as<std::string>(),
            "drive heartbeat lost");
  EXPECT_EQ(find_fault(faults, "can_bus_off")["stop_cause"].as<std::string>(), "CAN bus off");
  EXPECT_EQ(find_fault(faults, "command_silence")["stop_cause"].as<std::string>(),
            "command timeout");
  EXPECT_EQ(find_fault(faults, "nan_ranges")["stop_cause"].as<std::string>(), "horizontal_lidar");
  EXPECT_EQ(find_fault(faults, "sensor_dropout")["stop_cause"].as<std::string>(), "coronal_lidar");
  // The re-enable while the e-stop was still held was refused.
  int refused = 0;
  for (const auto& g : faults) {
    if (g["kind"].as<std::string>() == "reenable" &&
        g["reaction"].as<std::string>() == "enable refused: e-stop still present") {
      ++refused;
    }
  }
  EXPECT_EQ(refused, 1);
  const YAML::Node safety = r.report["safety"];
  EXPECT_EQ(safety["stops"]["e-stop"].as<int>(), 1);
  EXPECT_EQ(safety["stops"]["drive heartbeat lost"].as<int>(), 1);
  EXPECT_EQ(safety["stops"]["CAN bus off"].as<int>(), 1);
  EXPECT_EQ(safety["stops"]["command timeout"].as<int>(), 1);
  EXPECT_EQ(safety["enables_refused"].as<int>(), 1);
  EXPECT_EQ(safety["enables"].as<int>(), 4);  // mission start + three re-enables
  EXPECT_GE(r.report["can"]["canopen"]["estop_frames"].as<int>(), 4);  // one per drive
  EXPECT_GT(r.report["sensors"]["horizontal_lidar"]["malformed_scans"].as<int>(), 10);
  EXPECT_GE(r.report["can"]["canopen"]["heartbeat_losses"].as<int>(), 1);
  // pose_jump: the wheel odometry jumped 0.72 m; the localizer did not follow it (the scan
  // match decided) and the estimate stayed on the true trajectory.
  const YAML::Node loc = r.report["localization"];
  EXPECT_GE(loc["odometry_jumps"].as<int>() + loc["odometry_glitches_between_scans"].as<int>(), 1);
  EXPECT_LT(loc["error"]["ate_max_m"].as<double>(), 0.1);
  EXPECT_TRUE(r.report["mission"]["completed"].as<bool>());
  EXPECT_EQ(r.report["mission"]["collisions"].as<int>(), 0);
}

}  // namespace
}  // namespace strider::app
