#pragma once
// Fuzz harnesses for the sensor parsers, each the whole path the bytes take in the robot:
//   SCIP: line framing, reply assembly, the PP / VV / scan decoders, and the scanner's state
//     machine driven by the bytes as the "sensor's" output;
//   spinning lidar: the MSOP decoder for every model, the DIFOP decoder for each version, the
//     sweep assembler and the conversion to points;
//   MAVLink: the frame parser, every message decoder, and the IMU driver fed the bytes.
//   JPEG (MJPG camera frames): the header parser and the baseline decoder at the frame's size.
// Nothing may crash, hang, read out of bounds or produce a non-finite value from finite input.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <deque>
#include <span>

#include "strider/core/arena.hpp"
#include "strider/hal/jpeg/jpeg.hpp"
#include "strider/hal/lidar/packets.hpp"
#include "strider/hal/lidar/sweep.hpp"
#include "strider/hal/mavlink/mavlink_imu.hpp"
#include "strider/hal/scip/scip_scanner.hpp"
#include "strider/hal/sim/sim_clock.hpp"

namespace strider::fuzz {

// A link whose "device" sends the fuzz bytes, a few at a time; what the driver sends is dropped.
class FuzzLink final : public hal::ByteStream {
 public:
  FuzzLink(const std::uint8_t* d, std::size_t n) : data_(d), size_(n) {}
  core::Status open() override {
    open_ = true;
    return core::Status::ok();
  }
  void close() override { open_ = false; }
  [[nodiscard]] bool is_open() const override { return open_; }
  core::Status read(std::span<std::uint8_t> buf, std::size_t& n) override {
    n = 0;
    if (!open_) return {core::StatusCode::kNotConnected, "closed"};
    const std::size_t take = std::min<std::size_t>({buf.size(), size_ - at_, 61});
    for (std::size_t i = 0; i < take; ++i) buf[i] = data_[at_ + i];
    at_ += take;
    n = take;
    return core::Status::ok();
  }
  core::Status write(std::span<const std::uint8_t>) override { return core::Status::ok(); }
  [[nodiscard]] bool done() const { return at_ >= size_; }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t at_ = 0;
  bool open_ = false;
};

inline void check(bool ok) {
  if (!ok) std::abort();  // a finding
}

inline void run_scip(const std::uint8_t* data, std::size_t size) {
  hal::scip::LineAssembler lines;
  hal::scip::ReplyParser replies;
  hal::scip::SensorModel model;
  model.dmin = 23;
  model.dmax = 60000;
  static float ranges[1440];
  static float intensities[1440];
  for (std::size_t i = 0; i < size; ++i) {
    std::string_view line;
    hal::scip::Reply r;
    if (!lines.push(static_cast<char>(data[i]), line) || !replies.push(line, r)) continue;
    hal::scip::SensorModel m;
    (void)hal::scip::parse_parameters(r, m);
    hal::scip::VersionInfo v;
    (void)hal::scip::parse_version(r, v);
    for (const hal::scip::ScanRequest& req :
         {hal::scip::ScanRequest{0, 1080, 1, 3, false}, hal::scip::ScanRequest{0, 20, 1, 2, false},
          hal::scip::ScanRequest{100, 200, 3, 3, true}}) {
      std::uint32_t ts = 0;
      if (hal::scip::decode_scan(r, req, model, ts, ranges, intensities) ==
          hal::scip::ScanError::kNone) {
        for (std::uint32_t k = 0; k < req.count(); ++k) {
          check(std::isnan(ranges[k]) || (ranges[k] >= 0.023F && ranges[k] < 60.0F));
        }
      }
    }
  }
  // The driver's state machine on the same bytes.
  hal::sim::SimClock clock;
  FuzzLink link(data, size);
  core::Arena arena("fuzz");
  hal::scip::ScipScannerConfig cfg;
  cfg.time_sync_samples = 2;
  hal::scip::ScipScanner scanner(cfg, link, clock);
  hal::LaserScannerInfo info;
  info.steps = 1081;
  if (!scanner.init(arena, info)) return;
  for (int i = 0; i < 4000 && !link.done(); ++i) {
    clock.advance(core::from_ms(1));
    hal::LaserScan s;
    s.ranges = {ranges, 1081};
    (void)scanner.read_scan(s);
  }
}

inline void run_lidar(const std::uint8_t* data, std::size_t size) {
  static hal::lidar::RawPoint points[hal::lidar::kPointsPerPacket];
  const std::span<const std::uint8_t> bytes(data, size);
  hal::lidar::SweepAssembler sweeps(static_cast<std::uint16_t>(size > 0 ? data[0] * 140 : 0));
  for (const hal::lidar::Model model : {hal::lidar::Model::kVlp16, hal::lidar::Model::kC16}) {
    for (const hal::lidar::ReturnFilter f :
         {hal::lidar::ReturnFilter::kAll, hal::lidar::ReturnFilter::kStrongest}) {
      hal::lidar::DecoderConfig cfg;
      cfg.model = model;
      cfg.returns = f;
      hal::lidar::PacketInfo info;
      std::size_t n = 0;
      // The payload as a whole, and cut to each packet length the decoders accept.
      for (const std::size_t len :
           {size, std::min<std::size_t>(size, 1206), std::min<std::size_t>(size, 1212)}) {
        if (hal::lidar::decode_packet(bytes.subspan(0, len), cfg, info, points, n) !=
            hal::lidar::PacketError::kNone) {
          continue;
        }
        check(n <= hal::lidar::kPointsPerPacket);
        for (std::size_t k = 0; k < n; ++k) {
          check(points[k].azimuth < 36000 && points[k].ring < 16);
          check(points[k].distance >= cfg.range_min && points[k].distance <= cfg.range_max);
          (void)sweeps.place(points[k].azimuth);
          const hal::LidarPoint p =
              hal::lidar::to_point(points[k], hal::lidar::elevation_deg(cfg, info, points[k].ring));
          check(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));
        }
      }
    }
  }
  for (const std::uint8_t version : {std::uint8_t{3}, std::uint8_t{4}}) {
    hal::lidar::DeviceInfo d;
    if (hal::lidar::decode_difop(bytes.subspan(0, std::min<std::size_t>(size, 1206)), version, d) ==
        hal::lidar::DifopError::kNone) {
      check(d.rpm > 0 && d.rpm <= 1200);
    }
  }
}

inline void run_mavlink(const std::uint8_t* data, std::size_t size) {
  namespace mv = hal::mavlink;
  for (const bool signed_ok : {false, true}) {
    mv::ParserConfig pc;
    pc.accept_signed = signed_ok;
    mv::Parser parser(pc);
    mv::Frame f;
    parser.feed({data, size}, f, [](const mv::Frame& fr) {
      check(mv::find_message(fr.message_id) != nullptr);
      (void)mv::decode_heartbeat(fr);
      (void)mv::decode_raw_imu(fr);
      (void)mv::decode_scaled_imu(fr);
      (void)mv::decode_highres_imu(fr);
      (void)mv::decode_attitude(fr);
      (void)mv::decode_command_long(fr);
      (void)mv::decode_command_ack(fr);
    });
    const mv::ParserCounters& c = parser.counters();
    check(c.frames <= size / 8 + 1);  // the shortest frame: v1, empty payload
  }
  hal::sim::SimClock clock;
  FuzzLink link(data, size);
  core::Arena arena("fuzz");
  mv::MavlinkImuConfig cfg;
  cfg.queue = 64;
  mv::MavlinkImu imu(cfg, link, clock);
  if (!imu.init(arena)) return;
  hal::ImuSample out[16];
  for (int i = 0; i < 2000 && !link.done(); ++i) {
    clock.advance(core::from_ms(1));
    std::size_t n = 0;
    (void)imu.read(out, n);
    for (std::size_t k = 0; k < n; ++k) {
      for (int a = 0; a < 3; ++a)
        check(std::isfinite(out[k].accel[a]) && std::isfinite(out[k].gyro[a]));
    }
  }
}

inline void run_jpeg(const std::uint8_t* data, std::size_t size) {
  namespace jp = hal::jpeg;
  constexpr std::uint32_t kMax = 256;
  static core::Arena arena("fuzz-jpeg");
  static jp::JpegDecoder dec;
  static bool ready = dec.init(arena, kMax, kMax);
  check(ready);
  static std::uint8_t image[kMax * kMax * 3];
  jp::JpegInfo info;
  const jp::JpegError probed = dec.probe(data, size, info);
  if (probed != jp::JpegError::kNone) {
    check(dec.decode(data, size, image, 16, 16, 48) == probed);  // the same verdict
    return;
  }
  check(info.width > 0 && info.height > 0 && (info.components == 1 || info.components == 3));
  if (info.width > kMax || info.height > kMax) {
    check(dec.decode(data, size, image, info.width, info.height, 3 * info.width) ==
          jp::JpegError::kSize);
    return;
  }
  const jp::JpegError e = dec.decode(data, size, image, info.width, info.height, 3 * info.width);
  check(e != jp::JpegError::kSize && e != jp::JpegError::kCount);
  if (info.width > 1) {
    check(dec.decode(data, size, image, info.width - 1, info.height, 3 * info.width) ==
          jp::JpegError::kSize);
  }
}

}  // namespace strider::fuzz
