// The default mission end to end in-process: report contents and seed determinism.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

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

RunOutput run_mission(std::uint64_t seed, double seconds) {
  MissionConfig mission =
      load_mission(std::string(STRIDER_SOURCE_DIR) + "/config/missions/office.yaml");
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
  EXPECT_TRUE(rep["mission"]["completed"].as<bool>());
  EXPECT_DOUBLE_EQ(rep["mission"]["duration_s"].as<double>(), 2.0);
  EXPECT_GT(rep["realtime_factor"].as<double>(), 0.0);
  EXPECT_EQ(rep["scheduler"]["mode"].as<std::string>(), "lockstep");
  const YAML::Node tasks = rep["scheduler"]["tasks"];
  ASSERT_TRUE(tasks.IsSequence());
  ASSERT_EQ(tasks.size(), 8U);
  for (const auto& t : tasks) {
    const std::string name = t["name"].as<std::string>();
    EXPECT_GT(t["runs"].as<std::uint64_t>(), 0U) << name;
    EXPECT_GT(t["rate_hz"].as<double>(), 0.0) << name;
    EXPECT_GE(t["max_us"].as<double>(), t["avg_us"].as<double>()) << name;
    EXPECT_TRUE(t["group"].IsScalar());
    EXPECT_TRUE(t["overruns"].IsScalar());
    EXPECT_TRUE(t["slips"].IsScalar());
  }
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

TEST(Run, SameSeedSameRunOtherSeedOtherNoise) {
  const RunOutput a = run_mission(11, 1.0);
  const RunOutput b = run_mission(11, 1.0);
  const RunOutput c = run_mission(12, 1.0);
  EXPECT_EQ(a.trace, b.trace);
  EXPECT_GT(a.trace.size(), 300U);
  EXPECT_EQ(dump(a.report["sensors"]), dump(b.report["sensors"]));
  EXPECT_NE(dump(a.report["sensors"]), dump(c.report["sensors"]));
}

}  // namespace
}  // namespace strider::app
