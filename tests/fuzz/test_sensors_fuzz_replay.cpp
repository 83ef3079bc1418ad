// The sensor fuzz harnesses in the ordinary test run (and under ASan / UBSan in the asan preset):
// seeded mutations of valid traffic (a simulated Hokuyo's session, lidar packets of every model
// and DIFOP, a MAVLink stream, MJPG frames): bytes flipped, cut, duplicated, spliced.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "libjpeg_frames.hpp"
#include "sensors_harness.hpp"
#include "strider/core/rng.hpp"
#include "strider/hal/sim/sim_scip.hpp"

namespace strider::fuzz {
namespace {

// With STRIDER_FUZZ_SEEDS=DIR set, the valid inputs are also written to DIR/<target>/ as the
// libFuzzer targets' seed corpus (scripts/fuzz does this before fuzzing).
void write_seed(const char* target, std::size_t index, const std::vector<std::uint8_t>& bytes,
                std::size_t max_len) {
  const char* dir = std::getenv("STRIDER_FUZZ_SEEDS");
  if (dir == nullptr) return;
  const std::filesystem::path d = std::filesystem::path(dir) / target;
  std::filesystem::create_directories(d);
  std::ofstream f(d / ("seed-" + std::to_string(index)), std::ios::binary);
  f.write(reinterpret_cast<const char*>(bytes.data()),
          static_cast<std::streamsize>(std::min(bytes.size(), max_len)));
}

std::vector<std::uint8_t> mutate(core::Rng& rng, std::vector<std::uint8_t> s) {
  const int edits = 1 + static_cast<int>(rng.next() % 8);
  for (int e = 0; e < edits && !s.empty(); ++e) {
    const std::size_t at = rng.next() % s.size();
    switch (rng.next() % 5) {
      case 0:
        s[at] = static_cast<std::uint8_t>(rng.next());
        break;
      case 1:
        s.erase(s.begin() + static_cast<long>(at),
                s.begin() + static_cast<long>(std::min(s.size(), at + rng.next() % 40)));
        break;
      case 2: {
        const std::size_t from = rng.next() % s.size();
        const std::size_t len = std::min<std::size_t>(rng.next() % 64, s.size() - from);
        const std::vector<std::uint8_t> piece(s.begin() + static_cast<long>(from),
                                              s.begin() + static_cast<long>(from + len));
        s.insert(s.begin() + static_cast<long>(at), piece.begin(), piece.end());
        break;
      }
      case 3:
        s[at] ^= static_cast<std::uint8_t>(1U << (rng.next() % 8));
        break;
      default:
        s.resize(at);
        break;
    }
  }
  return s;
}

// What a simulated UTM-30LX sends in a session: the replies to a driver's handshake and scans.
std::vector<std::uint8_t> scip_session() {
  hal::sim::SimClock clock;
  hal::sim::SimScipDevice dev({}, clock, nullptr);
  const char* cmds[] = {
      "QT\n", "VV\n", "PP\n", "II\n", "TM0\n", "TM1\n", "TM2\n", "BM\n", "MD0000108001000\n"};
  for (const char* c : cmds)
    dev.receive({reinterpret_cast<const std::uint8_t*>(c), std::strlen(c)});
  std::vector<std::uint8_t> out;
  std::uint8_t buf[4096];
  for (int i = 0; i < 80; ++i) {
    clock.advance(core::from_ms(5));
    const std::size_t n = dev.transmit(buf);
    out.insert(out.end(), buf, buf + n);
  }
  return out;
}

TEST(SensorsFuzz, ScipSessionsMutated) {
  core::Rng rng(8);
  const std::vector<std::uint8_t> base = scip_session();
  ASSERT_GT(base.size(), 10000U);
  write_seed("scip", 0, base, 16384);
  run_scip(base.data(), base.size());
  for (int k = 0; k < 150; ++k) {
    const std::vector<std::uint8_t> s = mutate(rng, base);
    run_scip(s.data(), s.size());
  }
}

TEST(SensorsFuzz, LidarPacketsMutated) {
  core::Rng rng(9);
  std::vector<std::vector<std::uint8_t>> bases;
  for (const hal::lidar::EncoderConfig ec :
       {hal::lidar::EncoderConfig{hal::lidar::Model::kVlp16, 0, hal::lidar::ReturnMode::kStrongest},
        hal::lidar::EncoderConfig{hal::lidar::Model::kVlp16, 0, hal::lidar::ReturnMode::kDual},
        hal::lidar::EncoderConfig{hal::lidar::Model::kC16, 3, hal::lidar::ReturnMode::kStrongest},
        hal::lidar::EncoderConfig{hal::lidar::Model::kC16, 4, hal::lidar::ReturnMode::kDual}}) {
    std::vector<hal::lidar::Firing> f(hal::lidar::firings_per_packet(ec.mode));
    for (std::size_t i = 0; i < f.size(); ++i) {
      f[i].azimuth = static_cast<std::uint16_t>((35800 + i * 20) % 36000);
      for (std::size_t l = 0; l < 16; ++l) {
        f[i].distance[l] = 0.5F + static_cast<float>(l * i % 50);
        f[i].intensity[l] = static_cast<std::uint8_t>(l * 16);
      }
    }
    std::vector<std::uint8_t> b(1212);
    b.resize(hal::lidar::encode_packet(ec, f, 123456789, b));
    bases.push_back(b);
  }
  std::vector<std::uint8_t> d(1206);
  std::vector<float> el(16);
  for (std::size_t i = 0; i < 16; ++i)
    el[i] = hal::lidar::nominal_elevation_deg(hal::lidar::Model::kC16, 3, 0, i);
  (void)hal::lidar::encode_difop(3, 600, el, d);
  bases.push_back(d);
  for (std::size_t i = 0; i < bases.size(); ++i) {
    write_seed("lidar", i, bases[i], 1300);
    run_lidar(bases[i].data(), bases[i].size());
  }
  for (int k = 0; k < 4000; ++k) {
    std::vector<std::uint8_t> s = bases[rng.next() % bases.size()];
    // Mostly single-byte changes that keep the length (so the decoders go deep), some cuts.
    if (rng.uniform() < 0.8) {
      const int flips = 1 + static_cast<int>(rng.next() % 6);
      for (int e = 0; e < flips; ++e)
        s[rng.next() % s.size()] = static_cast<std::uint8_t>(rng.next());
    } else {
      s = mutate(rng, s);
    }
    run_lidar(s.data(), s.size());
  }
}

TEST(SensorsFuzz, MavlinkStreamsMutated) {
  namespace mv = hal::mavlink;
  core::Rng rng(10);
  std::vector<std::uint8_t> base;
  std::uint8_t p[mv::kMaxPayload] = {};
  std::uint8_t out[mv::kMaxFrame];
  mv::Heartbeat hb;
  hb.type = 10;
  hb.autopilot = 3;
  std::size_t n = mv::encode_v2(out, {0, 1, 1}, mv::kHeartbeat, {p, mv::pack(hb, p)});
  base.insert(base.end(), out, out + n);
  for (std::uint8_t i = 0; i < 40; ++i) {
    mv::HighresImu h;
    h.time_usec = 1000U * i;
    h.acc[2] = -9.8F;
    n = mv::encode_v2(out, {i, 1, 1}, mv::kHighresImu, {p, mv::pack(h, p)});
    base.insert(base.end(), out, out + n);
    mv::ScaledImu s;
    s.time_boot_ms = i;
    s.acc[0] = static_cast<std::int16_t>(i * 100);
    n = mv::encode_v1(out, {i, 1, 1}, mv::kScaledImu, {p, mv::pack(s, p)});
    base.insert(base.end(), out, out + n);
    mv::Attitude a;
    a.roll = 0.1F * i;
    n = mv::encode_v2(out, {i, 1, 1}, mv::kAttitude, {p, mv::pack(a, p)});
    base.insert(base.end(), out, out + n);
  }
  write_seed("mavlink", 0, base, 4096);
  run_mavlink(base.data(), base.size());
  for (int k = 0; k < 1500; ++k) {
    const std::vector<std::uint8_t> s = mutate(rng, base);
    run_mavlink(s.data(), s.size());
  }
}

// A camera-like frame from libjpeg: `dht` false cuts the Huffman tables out as MJPG does.
std::vector<std::uint8_t> jpeg_frame(int w, int h, int hs, int vs, unsigned restart, bool dht) {
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(w) * h * 3);
  for (std::size_t i = 0; i < rgb.size(); ++i) {
    const std::size_t x = i % (static_cast<std::size_t>(w) * 3),
                      y = i / (static_cast<std::size_t>(w) * 3);
    rgb[i] = static_cast<std::uint8_t>((x * 7 + y * 13) ^ (x / 5));
  }
  test::JpegEncodeOptions o;
  o.h = hs;
  o.v = vs;
  o.quality = 75;
  o.restart = restart;
  const std::vector<std::uint8_t> data = test::encode_jpeg(rgb.data(), w, h, o, JCS_RGB);
  return dht ? data : test::strip_dht(data);
}

TEST(SensorsFuzz, JpegFramesMutated) {
  core::Rng rng(11);
  const std::vector<std::vector<std::uint8_t>> bases = {jpeg_frame(64, 48, 2, 1, 0, false),
                                                        jpeg_frame(40, 32, 2, 2, 2, true),
                                                        jpeg_frame(24, 24, 1, 1, 1, false)};
  for (std::size_t i = 0; i < bases.size(); ++i) {
    write_seed("jpeg", i, bases[i], 8192);
    run_jpeg(bases[i].data(), bases[i].size());
  }
  for (int k = 0; k < 3000; ++k) {
    std::vector<std::uint8_t> s = bases[rng.next() % bases.size()];
    if (rng.uniform() < 0.7) {
      const int flips = 1 + static_cast<int>(rng.next() % 4);
      for (int e = 0; e < flips; ++e)
        s[rng.next() % s.size()] = static_cast<std::uint8_t>(rng.next());
    } else {
      s = mutate(rng, s);
    }
    run_jpeg(s.data(), s.size());
  }
}

}  // namespace
}  // namespace strider::fuzz
