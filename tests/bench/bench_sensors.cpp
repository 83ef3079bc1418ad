// Sensor decode throughput on one core (host time, medians of repeated runs):
//   scip_scans_per_s     SCIP 2.0 MD scans of a UTM-30LX (1081 steps, 3-character values, 52 data
//                        lines with sums) through line framing, reply assembly and decoding
//   lidar_packets_per_s  VLP-16 data packets (1206 bytes, 384 returns) decoded, cut into sweeps
//                        and converted to points in Strider's frame; C16 v4 and dual return are
//                        printed before it. A C16 sends ~833 packets/s: at the target of
//                        200 k/s that is 0.4 % of a core.
//   udp_packets_per_s    the same packets sent over loopback UDP and taken by the driver with
//                        recvmmsg (kernel receive path included; the sender shares the core)
//   mavlink_frames_per_s MAVLink 2 HIGHRES_IMU frames parsed (CRC checked) and decoded
// The last line is `sensors scip_scans_per_s=... lidar_packets_per_s=... mavlink_frames_per_s=...`.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <utility>
#include <vector>

#include "libjpeg_frames.hpp"
#include "strider/core/arena.hpp"
#include "strider/hal/jpeg/jpeg.hpp"
#include "strider/hal/lidar/packets.hpp"
#include "strider/hal/lidar/sweep.hpp"
#include "strider/hal/linux/linux_clock.hpp"
#include "strider/hal/linux/udp_lidar.hpp"
#include "strider/hal/mavlink/mavlink.hpp"
#include "strider/hal/scip/scip.hpp"
#include "strider/hal/sim/sim_clock.hpp"
#include "strider/hal/sim/sim_scip.hpp"

namespace strider {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

class Wall final : public hal::sim::ScanSource {
 public:
  void scan(std::uint64_t index, std::span<std::uint32_t> mm,
            std::span<std::uint32_t> in) override {
    for (std::size_t i = 0; i < mm.size(); ++i) {
      mm[i] = 500 + static_cast<std::uint32_t>((i * 37 + index * 11) % 29000);
      in[i] = 0;
    }
  }
};

double scip_scans_per_s() {
  hal::sim::SimClock clock;
  Wall wall;
  hal::sim::SimScipDevice dev({}, clock, &wall);
  const char* cmd = "BM\nMD0000108001000\n";
  dev.receive({reinterpret_cast<const std::uint8_t*>(cmd), std::strlen(cmd)});
  std::vector<std::uint8_t> stream;
  std::uint8_t buf[8192];
  for (int i = 0; i < 400; ++i) {  // 10 s of scans
    clock.advance(core::from_ms(25));
    const std::size_t n = dev.transmit(buf);
    stream.insert(stream.end(), buf, buf + n);
  }
  hal::scip::SensorModel m;
  m.dmin = 23;
  m.dmax = 60000;
  const hal::scip::ScanRequest req{0, 1080, 1, 3, false};
  std::vector<float> ranges(1081);
  std::vector<double> rates;
  double sink = 0;
  for (int rep = 0; rep < 7; ++rep) {
    hal::scip::LineAssembler lines;
    hal::scip::ReplyParser replies;
    std::size_t scans = 0;
    const auto t0 = Clock::now();
    for (int pass = 0; pass < 5; ++pass) {
      for (const std::uint8_t b : stream) {
        std::string_view line;
        hal::scip::Reply r;
        if (!lines.push(static_cast<char>(b), line) || !replies.push(line, r)) continue;
        std::uint32_t ts = 0;
        if (hal::scip::decode_scan(r, req, m, ts, ranges, {}) == hal::scip::ScanError::kNone) {
          ++scans;
          sink += ranges[540];
        }
      }
    }
    rates.push_back(static_cast<double>(scans) / seconds_since(t0));
  }
  if (sink == 1.2345) std::printf(" ");
  return median(rates);
}

std::vector<std::uint8_t> packet(const hal::lidar::EncoderConfig& ec, std::size_t k) {
  std::vector<hal::lidar::Firing> f(hal::lidar::firings_per_packet(ec.mode));
  for (std::size_t i = 0; i < f.size(); ++i) {
    f[i].azimuth = static_cast<std::uint16_t>(((k * f.size() + i) * 20) % 36000);
    for (std::size_t l = 0; l < 16; ++l) {
      f[i].distance[l] = 1.0F + static_cast<float>((l * 7 + i * 3 + k) % 400) * 0.1F;
      f[i].intensity[l] = static_cast<std::uint8_t>(l * 9);
    }
  }
  std::vector<std::uint8_t> out(1212);
  out.resize(hal::lidar::encode_packet(ec, f, k * 1327000ULL, out));
  return out;
}

double lidar_packets_per_s(const hal::lidar::EncoderConfig& ec) {
  std::vector<std::vector<std::uint8_t>> packets;
  for (std::size_t k = 0; k < 150; ++k) packets.push_back(packet(ec, k));
  hal::lidar::DecoderConfig cfg;
  cfg.model = ec.model;
  std::vector<hal::lidar::RawPoint> raw(hal::lidar::kPointsPerPacket);
  std::vector<hal::LidarPoint> pts(hal::lidar::kPointsPerPacket);
  core::Arena arena("bench");
  hal::lidar::PointConverter conv;
  if (!conv.init(arena)) return 0;
  std::vector<float> el(16);
  for (std::size_t i = 0; i < 16; ++i) {
    el[i] = hal::lidar::nominal_elevation_deg(ec.model, ec.version, hal::lidar::kVlp16Product, i);
  }
  conv.set_elevations(el);
  std::vector<double> rates;
  double sink = 0;
  for (int rep = 0; rep < 7; ++rep) {
    hal::lidar::SweepAssembler sweeps;
    std::size_t done = 0;
    const auto t0 = Clock::now();
    for (int pass = 0; pass < 200; ++pass) {
      for (const auto& p : packets) {
        hal::lidar::PacketInfo info;
        std::size_t n = 0;
        if (hal::lidar::decode_packet(p, cfg, info, raw, n) != hal::lidar::PacketError::kNone)
          continue;
        for (std::size_t i = 0; i < n; ++i) {
          (void)sweeps.place(raw[i].azimuth);
          pts[i] = conv.convert(raw[i]);
        }
        sink += pts[n / 2].x;
        ++done;
      }
    }
    rates.push_back(static_cast<double>(done) / seconds_since(t0));
  }
  if (sink == 1.2345) std::printf(" ");
  return median(rates);
}

double udp_packets_per_s() {
  hal::linux_backend::LinuxClock clock;
  core::Arena arena("bench");
  hal::linux_backend::UdpLidarConfig cfg;
  cfg.bind_address = "127.0.0.1";
  cfg.data_port = 0;
  hal::linux_backend::UdpSpinningLidar lidar(cfg, clock);
  if (!lidar.init(arena).is_ok()) return 0;
  const int tx = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  to.sin_port = htons(lidar.data_port());
  std::vector<std::vector<std::uint8_t>> packets;
  for (std::size_t k = 0; k < 150; ++k) packets.push_back(packet({}, k));
  std::vector<hal::LidarPoint> pts(16 * 2000);
  std::vector<double> rates;
  for (int rep = 0; rep < 5; ++rep) {
    const std::uint64_t before = lidar.counters().packets;
    const auto t0 = Clock::now();
    for (int pass = 0; pass < 20; ++pass) {
      // Bursts of 100 packets (well inside the socket buffer), then the driver takes them.
      for (std::size_t k = 0; k < packets.size(); ++k) {
        (void)::sendto(tx, packets[k].data(), packets[k].size(), 0,
                       reinterpret_cast<sockaddr*>(&to), sizeof to);
        if (k % 100 == 99 || k + 1 == packets.size()) {
          for (;;) {
            hal::LidarBatch b;
            b.points = pts;
            if (!lidar.read(b).is_ok()) break;
          }
        }
      }
    }
    rates.push_back(static_cast<double>(lidar.counters().packets - before) / seconds_since(t0));
  }
  ::close(tx);
  return median(rates);
}

double mavlink_frames_per_s() {
  namespace mv = hal::mavlink;
  std::vector<std::uint8_t> stream;
  std::uint8_t p[mv::kMaxPayload] = {};
  std::uint8_t out[mv::kMaxFrame];
  for (std::uint32_t i = 0; i < 2000; ++i) {
    mv::HighresImu h;
    h.time_usec = 1000ULL * i;
    h.acc[0] = 0.01F * static_cast<float>(i % 100);
    h.acc[2] = -9.8F;
    h.gyro[1] = 0.001F * static_cast<float>(i % 50);
    h.temperature = 31.5F;
    h.fields_updated = 0x1FFF;
    const std::size_t n = mv::encode_v2(out, {static_cast<std::uint8_t>(i), 1, 1}, mv::kHighresImu,
                                        {p, mv::pack(h, p)});
    stream.insert(stream.end(), out, out + n);
  }
  std::vector<double> rates;
  double sink = 0;
  for (int rep = 0; rep < 7; ++rep) {
    mv::Parser parser;
    mv::Frame f;
    std::size_t frames = 0;
    const auto t0 = Clock::now();
    for (int pass = 0; pass < 50; ++pass) {
      parser.feed(stream, f, [&](const mv::Frame& fr) {
        sink += mv::decode_highres_imu(fr).acc[0];
        ++frames;
      });
    }
    rates.push_back(static_cast<double>(frames) / seconds_since(t0));
  }
  if (sink == 1.2345) std::printf(" ");
  return median(rates);
}

// A 640 x 480 4:2:2 camera frame as MJPG sends it (libjpeg's standard tables, no DHT needed).
std::vector<std::uint8_t> camera_jpeg(int w, int h) {
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(w) * h * 3);
  std::uint32_t rng = 99;
  for (std::size_t y = 0; y < static_cast<std::size_t>(h); ++y) {
    for (std::size_t x = 0; x < static_cast<std::size_t>(w) * 3; ++x) {
      rng = rng * 1664525U + 1013904223U;
      // Smooth shading with edges and a little noise, like an indoor scene.
      rgb[y * w * 3 + x] = static_cast<std::uint8_t>((x / 3 + y) / 4 % 200 +
                                                     ((x / 90 + y / 60) % 2) * 40 + (rng >> 29));
    }
  }
  test::JpegEncodeOptions o;
  o.quality = 80;
  return test::encode_jpeg(rgb.data(), w, h, o, JCS_RGB);
}

// Strider's fixed-memory decoder and, for scale, libjpeg-turbo (SIMD, allocating per frame)
// with the same replicated chroma.
std::pair<double, double> jpeg_frames_per_s() {
  constexpr int kW = 640, kH = 480;
  const std::vector<std::uint8_t> frame = camera_jpeg(kW, kH);
  std::vector<std::uint8_t> bgr(static_cast<std::size_t>(kW) * kH * 3);
  core::Arena arena("bench-jpeg");
  hal::jpeg::JpegDecoder dec;
  if (!dec.init(arena, kW, kH)) return {0, 0};
  std::vector<double> ours, turbo;
  for (int rep = 0; rep < 5; ++rep) {
    auto t0 = Clock::now();
    int n = 0;
    for (; n < 40; ++n) {
      if (dec.decode(frame.data(), frame.size(), bgr.data(), kW, kH, kW * 3) !=
          hal::jpeg::JpegError::kNone)
        return {0, 0};
    }
    ours.push_back(n / seconds_since(t0));
    t0 = Clock::now();
    for (n = 0; n < 40; ++n) {
      jpeg_decompress_struct d{};
      jpeg_error_mgr err{};
      d.err = jpeg_std_error(&err);
      jpeg_create_decompress(&d);
      jpeg_mem_src(&d, frame.data(), static_cast<unsigned long>(frame.size()));
      (void)jpeg_read_header(&d, TRUE);
      d.out_color_space = JCS_EXT_BGR;
      d.do_fancy_upsampling = FALSE;
      jpeg_start_decompress(&d);
      while (d.output_scanline < d.output_height) {
        JSAMPROW r = &bgr[static_cast<std::size_t>(d.output_scanline) * kW * 3];
        jpeg_read_scanlines(&d, &r, 1);
      }
      jpeg_finish_decompress(&d);
      jpeg_destroy_decompress(&d);
    }
    turbo.push_back(n / seconds_since(t0));
  }
  return {median(ours), median(turbo)};
}

}  // namespace
}  // namespace strider

int main() {
  using namespace strider;
  const double scip = scip_scans_per_s();
  const double vlp = lidar_packets_per_s({});
  const double c16 =
      lidar_packets_per_s({hal::lidar::Model::kC16, 4, hal::lidar::ReturnMode::kStrongest});
  const double dual =
      lidar_packets_per_s({hal::lidar::Model::kVlp16, 0, hal::lidar::ReturnMode::kDual});
  const double udp = udp_packets_per_s();
  const double mav = mavlink_frames_per_s();
  const auto [jpeg, turbo] = jpeg_frames_per_s();
  std::printf(
      "lidar c16_v4_packets_per_s=%.0f vlp16_dual_packets_per_s=%.0f udp_packets_per_s=%.0f\n", c16,
      dual, udp);
  std::printf("lidar core share at 833 C16 packets/s: %.3f %%\n", 833.0 / c16 * 100.0);
  std::printf(
      "camera mjpg_640x480_frames_per_s=%.0f libjpeg_turbo_frames_per_s=%.0f "
      "core_share_at_30_fps=%.1f "
      "%%\n",
      jpeg, turbo, jpeg > 0 ? 30.0 / jpeg * 100.0 : 0.0);
  std::printf("sensors scip_scans_per_s=%.0f lidar_packets_per_s=%.0f mavlink_frames_per_s=%.0f\n",
              scip, vlp, mav);
  return 0;
}
