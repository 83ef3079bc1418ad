// `strider lidar decode` on a capture written here: CSV header and rows worked out from the
// packets, the port and source filters, DIFOP angles, rejections in the summary, bad options.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "lidar_cli.hpp"
#include "strider/hal/lidar/packets.hpp"
#include "strider/hal/lidar/pcap.hpp"

namespace strider::app {
namespace {

std::string slurp(std::FILE* f) {
  std::rewind(f);
  std::string s;
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) s.append(buf, n);
  return s;
}

struct Result {
  int rc;
  std::string out, err;
};

Result run(std::vector<const char*> args) {
  std::FILE* out = std::tmpfile();
  std::FILE* err = std::tmpfile();
  const int rc = cmd_lidar(static_cast<int>(args.size()), args.data(), out, err);
  Result r{rc, slurp(out), slurp(err)};
  std::fclose(out);
  std::fclose(err);
  return r;
}

std::vector<std::uint8_t> packet(hal::lidar::Model m, std::uint8_t version, std::size_t k) {
  std::vector<hal::lidar::Firing> f(24);
  for (std::size_t i = 0; i < f.size(); ++i) {
    f[i].azimuth = static_cast<std::uint16_t>((k * 24 + i) * 20 % 36000);
    for (std::size_t l = 0; l < 16; ++l) {
      f[i].distance[l] = l == 0 ? 10.0F : 0.0F;  // one return per firing: channel 0 at 10 m
      f[i].intensity[l] = 42;
    }
  }
  std::vector<std::uint8_t> out(1212);
  out.resize(
      hal::lidar::encode_packet({m, version, hal::lidar::ReturnMode::kStrongest}, f, 0, out));
  return out;
}

std::string capture(const char* name, hal::lidar::Model m, std::uint8_t version, bool with_difop) {
  const std::string path = (std::filesystem::temp_directory_path() / name).string();
  hal::lidar::PcapWriter w;
  std::string error;
  EXPECT_TRUE(w.open(path, error)) << error;
  std::uint32_t sensor = 0, host = 0, other = 0;
  EXPECT_TRUE(hal::lidar::parse_ipv4("192.168.1.201", sensor));
  EXPECT_TRUE(hal::lidar::parse_ipv4("192.168.1.102", host));
  EXPECT_TRUE(hal::lidar::parse_ipv4("192.168.1.77", other));
  std::vector<std::uint8_t> difop(1206);
  if (with_difop) {
    std::vector<float> el(16);
    for (std::size_t i = 0; i < 16; ++i)
      el[i] = hal::lidar::nominal_elevation_deg(m, version, 0, i) + 0.5F;
    (void)hal::lidar::encode_difop(version, 600, el, difop);
    EXPECT_TRUE(w.write({0, sensor, host, 2369, 2369, difop}));
  }
  for (std::size_t k = 0; k < 3; ++k) {
    const std::vector<std::uint8_t> p = packet(m, version, k);
    const std::int64_t t = 1'000'000'000LL + static_cast<std::int64_t>(k) * 1'327'000;
    EXPECT_TRUE(w.write({t, sensor, host, 2368, 2368, p}));
  }
  const std::vector<std::uint8_t> p = packet(m, version, 9);
  EXPECT_TRUE(w.write({2'000'000'000LL, other, host, 2368, 2368, p}));  // another sender
  EXPECT_TRUE(w.write({2'000'000'000LL, sensor, host, 2368, 2368, {p.data(), 1000}}));  // short
  EXPECT_TRUE(w.write({2'000'000'000LL, sensor, host, 2368, 9999, p}));  // another port
  w.close();
  return path;
}

TEST(LidarCli, DecodesAVlp16CaptureToCsv) {
  const std::string path = capture("strider_cli_vlp16.pcap", hal::lidar::Model::kVlp16, 0, false);
  const Result r =
      run({"decode", "--model", "vlp16", "--pcap", path.c_str(), "--source", "192.168.1.201"});
  ASSERT_EQ(r.rc, 0) << r.err;
  const std::string header = "packet,azimuth_deg,elevation_deg,distance_m,intensity,time_s\n";
  ASSERT_EQ(r.out.substr(0, header.size()), header);
  std::size_t rows = 0;
  for (const char c : r.out) rows += c == '\n' ? 1 : 0;
  EXPECT_EQ(rows, 1U + 3U * 24U);  // 3 packets of 24 firings, one return each
  // Packet 0, firing 0: azimuth 0, laser 0 at -15 deg, 10 m, intensity 42, time 0. Firing 1
  // (the block's second sequence): 0.20 deg, 55.296 us.
  EXPECT_NE(r.out.find("\n0,0.00,-15.00,10.0000,42,0.000000000\n"), std::string::npos)
      << r.out.substr(0, 300);
  EXPECT_NE(r.out.find("\n0,0.20,-15.00,10.0000,42,0.000055296\n"), std::string::npos);
  // Packet 1 starts 1.327 ms later on the capture clock.
  EXPECT_NE(r.out.find("\n1,4.80,-15.00,10.0000,42,0.001327000\n"), std::string::npos);
  EXPECT_NE(r.err.find("packets=3 points=72"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("rejected_wrong length=1"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("foreign=1"), std::string::npos);
  EXPECT_NE(r.err.find("other_ports=1"), std::string::npos);
  std::filesystem::remove(path);
}

TEST(LidarCli, C16UsesTheCapturedDifopAngles) {
  const std::string path = capture("strider_cli_c16.pcap", hal::lidar::Model::kC16, 4, true);
  const Result r =
      run({"decode", "--model", "c16", "--pcap", path.c_str(), "--source", "192.168.1.201"});
  ASSERT_EQ(r.rc, 0) << r.err;
  // v4: channel 0 nominally -16 deg; the DIFOP table says -15.5. 4 mm units: 10 m exactly.
  EXPECT_NE(r.out.find("\n0,0.00,-15.50,10.0000,42,0.000000000\n"), std::string::npos)
      << r.out.substr(0, 300);
  EXPECT_NE(r.err.find("difop=1"), std::string::npos) << r.err;
  std::filesystem::remove(path);
}

TEST(LidarCli, BadOptionsAndFilesAreClearErrors) {
  EXPECT_EQ(run({"decode", "--model", "hdl64", "--pcap", "x"}).rc, 2);
  EXPECT_NE(run({"decode", "--model", "hdl64", "--pcap", "x"}).err.find("vlp16 or c16"),
            std::string::npos);
  EXPECT_EQ(run({"decode", "--model", "vlp16"}).rc, 2);
  const Result missing = run({"decode", "--model", "vlp16", "--pcap", "/nonexistent/cap.pcap"});
  EXPECT_EQ(missing.rc, 1);
  EXPECT_NE(missing.err.find("/nonexistent/cap.pcap"), std::string::npos);
  EXPECT_EQ(run({"decode", "--model", "vlp16", "--pcap", "x", "--source", "1.2.3"}).rc, 2);
  EXPECT_EQ(run({"record"}).rc, 2);
  EXPECT_EQ(run({"--help"}).rc, 0);
}

}  // namespace
}  // namespace strider::app
