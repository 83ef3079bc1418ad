// The wire-level mission (config/missions/office-wire.yaml): the Linux drivers read simulated
// devices through a pty and loopback UDP. A short run checks every link carries its protocol
// cleanly; the whole mission (host-speed builds) must detect what the direct simulation does.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <vector>

#include "strider/app/config.hpp"
#include "strider/app/runtime.hpp"
#include "strider/core/arena.hpp"
#include "strider/hal/lidar/packets.hpp"
#include "strider/hal/lidar/pcap.hpp"
#include "strider/hal/linux/linux_clock.hpp"
#include "strider/hal/linux/udp_lidar.hpp"

namespace strider::app {
namespace {

namespace fs = std::filesystem;

YAML::Node run(const char* file, double seconds, const std::string& capture = {}) {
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
  options.lidar_capture = capture;
  const RunSummary summary = runtime.run(options);
  const std::string path = (dir / "report.json").string();
  EXPECT_TRUE(runtime.write_report(path, options, summary, err)) << err.text;
  YAML::Node report = YAML::LoadFile(path);
  fs::remove_all(dir);
  return report;
}

// Replays a capture's data packets over loopback UDP into the driver; returns the points it
// decoded, and the points the decoder finds in the capture directly.
void replay(const std::string& pcap, std::uint64_t& replayed, std::uint64_t& direct) {
  hal::linux_backend::LinuxClock clock;
  core::Arena arena("replay");
  hal::linux_backend::UdpLidarConfig cfg;
  cfg.decoder.model = hal::lidar::Model::kC16;
  cfg.bind_address = "127.0.0.1";
  cfg.data_port = 0;
  cfg.sensor_address = "127.0.0.1";
  cfg.ring_packets = 512;
  cfg.max_points_per_batch = 16 * 1800;
  hal::linux_backend::UdpSpinningLidar lidar(cfg, clock);
  ASSERT_TRUE(lidar.init(arena).is_ok()) << lidar.error();
  const int tx = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  to.sin_port = htons(lidar.data_port());
  hal::lidar::PcapReader reader;
  std::string error;
  ASSERT_TRUE(reader.open(pcap, error)) << error;
  std::vector<hal::LidarPoint> points(16 * 1800);
  std::vector<hal::lidar::RawPoint> raw(hal::lidar::kPointsPerPacket);
  const auto drain = [&] {
    for (;;) {
      hal::LidarBatch b;
      b.points = points;
      if (!lidar.read(b).is_ok()) break;
      replayed += b.count;
    }
  };
  hal::lidar::Datagram d;
  int sent = 0;
  while (reader.next(d)) {
    hal::lidar::PacketInfo info;
    std::size_t n = 0;
    ASSERT_EQ(hal::lidar::decode_packet(d.payload, cfg.decoder, info, raw, n),
              hal::lidar::PacketError::kNone);
    direct += n;
    ASSERT_EQ(::sendto(tx, d.payload.data(), d.payload.size(), 0, reinterpret_cast<sockaddr*>(&to),
                       sizeof to),
              static_cast<ssize_t>(d.payload.size()));
    if (++sent % 64 == 0) drain();  // well inside the socket buffer
  }
  drain();
  ::close(tx);
  EXPECT_GT(sent, 1000);  // 2 s at ~750 packets/s
  EXPECT_EQ(lidar.counters().packets, static_cast<std::uint64_t>(sent));
  EXPECT_EQ(lidar.counters().kernel_drops, 0U);
  EXPECT_EQ(lidar.counters().late_points, 0U);
}

TEST(Wire, EveryLinkCarriesItsProtocolCleanly) {
  char tmpl[] = "/tmp/strider_wire_cap_XXXXXX";
  const fs::path cap_dir = mkdtemp(tmpl);
  const std::string capture = (cap_dir / "lidar.pcap").string();
  const YAML::Node r = run("office-wire.yaml", 8.0, capture);
  // The capture the wire lidar left, replayed over loopback UDP into the driver, gives every
  // point the decoder finds in it (the last, unfinished sweep's included).
  std::uint64_t replayed = 0, direct = 0;
  replay(capture, replayed, direct);
  EXPECT_GT(direct, 400'000U);
  EXPECT_EQ(replayed, direct);
  fs::remove_all(cap_dir);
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
  // The runs may differ in length by a few seconds (a pty delivers in host time, so the drivers
  // see their data a simulated millisecond apart from one run to the next, and the robot's
  // path differs slightly): compare rates, not totals. 10 revolutions per second on both.
  const auto per_second = [](const YAML::Node& r, const char* key) {
    return r["sensors"]["spinning_lidar"][key].as<double>() /
           r["mission"]["duration_s"].as<double>();
  };
  EXPECT_NEAR(per_second(wire, "sweeps"), per_second(direct, "sweeps"), 0.1);
  const auto per_sweep = [](const YAML::Node& r) {
    return r["sensors"]["spinning_lidar"]["points"].as<double>() /
           r["sensors"]["spinning_lidar"]["sweeps"].as<double>();
  };
  EXPECT_NEAR(per_sweep(wire) / per_sweep(direct), 1.0, 0.03);
}
#endif

}  // namespace
}  // namespace strider::app
