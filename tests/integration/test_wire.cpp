// The wire-level mission (config/missions/office-wire.yaml): the Linux drivers read simulated
// devices through a pty and loopback UDP. A short run checks every link carries its protocol
// cleanly; the whole mission (host-speed builds) must detect what the direct simulation does.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "strider/app/config.hpp"
#include "strider/app/runtime.hpp"

namespace strider::app {
namespace {

namespace fs = std::filesystem;

YAML::Node run(const char* file, double seconds, bool capture = false) {
  MissionConfig mission =
      load_mission(std::string(STRIDER_SOURCE_DIR) + "/config/missions/" + file);
  Runtime runtime(std::move(mission));
  ErrorText err;
  EXPECT_TRUE(runtime.init(1, RunMode::kLockstep, err)) << err.text;
  char tmpl[] = "/tmp/strider_wire_XXXXXX";
  const fs::path dir = mkdtemp(tmpl);
  RunOptions options;
  options.duration_s = seconds;
  options.seed = 1;
  options.progress = false;
  if (capture) options.lidar_capture = (dir / "lidar.pcap").string();
  const RunSummary summary = runtime.run(options);
  const std::string path = (dir / "report.json").string();
  EXPECT_TRUE(runtime.write_report(path, options, summary, err)) << err.text;
  YAML::Node report = YAML::LoadFile(path);
  if (capture) {
    EXPECT_GT(fs::file_size(dir / "lidar.pcap"), 100'000U);  // 2 s of packets
  }
  fs::remove_all(dir);
  return report;
}

TEST(Wire, EveryLinkCarriesItsProtocolCleanly) {
  const YAML::Node r = run("office-wire.yaml", 8.0, true);
  const YAML::Node w = r["sensors"]["wire"];
  ASSERT_TRUE(w) << "no wire section in the report";
  for (const char* name : {"coronal_lidar", "horizontal_lidar"}) {
    const YAML::Node s = w[name];
    EXPECT_EQ(s["state"].as<std::string>(), "streaming") << name;
    EXPECT_EQ(s["connects"].as<int>(), 1) << name;
    // 40 Hz for 8 s less the handshake; every scan the device sent was decoded.
    EXPECT_GT(s["scans"].as<int>(), 280) << name;
    EXPECT_LE(s["device_scans_sent"].as<int>() - s["scans"].as<int>(), 1) << name;
    for (const char* c :
         {"bad_checksum", "bad_length", "bad_status", "timeouts", "restarts", "link_lost"}) {
      EXPECT_EQ(s[c].as<int>(), 0) << name << " " << c;
    }
  }
  const YAML::Node l = w["spinning_lidar"];
  EXPECT_GT(l["packets"].as<int>(), 5000);  // ~750 packets/s
  // Those sent since the lidar task last ran (every 100 ms, ~75 packets) are still queued.
  EXPECT_LE(l["packets_sent"].as<int>() - l["packets"].as<int>(), 90);
  EXPECT_EQ(l["malformed"].as<int>(), 0);
  EXPECT_EQ(l["kernel_drops"].as<int>(), 0);
  EXPECT_EQ(l["late_points"].as<int>(), 0);
  EXPECT_EQ(l["foreign"].as<int>(), 0);
  EXPECT_GE(l["sweeps"].as<int>(), 78);  // 10 Hz
  const YAML::Node i = w["imu"];
  EXPECT_EQ(i["interval_acks"].as<int>(), 2);
  EXPECT_GT(i["samples"].as<int>(), 1400);  // 200 Hz once requested
  EXPECT_EQ(i["crc_errors"].as<int>(), 0);
  EXPECT_EQ(i["sequence_gaps"].as<int>(), 0);
  // The perception tasks saw the drivers' data as they see the simulated sensors'.
  EXPECT_GT(r["sensors"]["spinning_lidar"]["sweeps"].as<int>(), 70);
  EXPECT_EQ(r["sensors"]["spinning_lidar"]["malformed_batches"].as<int>(), 0);
  EXPECT_GT(r["sensors"]["imu"]["samples"].as<int>(), 1400);
}

#if STRIDER_WIRE_FULL_MISSION
double distance(const YAML::Node& a, const YAML::Node& b) {
  return std::hypot(a["x"].as<double>() - b["x"].as<double>(),
                    a["y"].as<double>() - b["y"].as<double>());
}

TEST(Wire, WholeMissionDetectsWhatTheDirectSimulationDoes) {
  const YAML::Node direct = run("office.yaml", 300.0);
  const YAML::Node wire = run("office-wire.yaml", 300.0);
  EXPECT_TRUE(wire["mission"]["completed"].as<bool>());
  for (const char* kind : {"doors", "stairs"}) {
    const YAML::Node d = direct["detections"][kind];
    const YAML::Node w = wire["detections"][kind];
    ASSERT_EQ(w.size(), d.size()) << kind;
    // Each wire detection has a direct one nearby: the same structures, found from the same
    // data through other code paths (quantised to 2.5 mm and 0.01 deg, stamped by the drivers).
    for (std::size_t i = 0; i < w.size(); ++i) {
      double best = 1e9;
      for (std::size_t k = 0; k < d.size(); ++k) best = std::min(best, distance(w[i], d[k]));
      EXPECT_LT(best, 0.4) << kind << " " << i;
    }
  }
  EXPECT_EQ(wire["sensors"]["spinning_lidar"]["sweeps"].as<int>(),
            direct["sensors"]["spinning_lidar"]["sweeps"].as<int>());
  const double pd = direct["sensors"]["spinning_lidar"]["points"].as<double>();
  const double pw = wire["sensors"]["spinning_lidar"]["points"].as<double>();
  EXPECT_NEAR(pw / pd, 1.0, 0.02);
}
#endif

}  // namespace
}  // namespace strider::app
