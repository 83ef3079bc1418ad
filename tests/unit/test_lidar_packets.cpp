// Spinning-lidar packets to the byte: hand-built VLP-16 and Leishen C16 (v3 and v4) payloads
// with values worked out from the layouts, every bad input of drivers.md, dual return, DIFOP,
// the sweep assembler at the wrap, and pcap files written and read back.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "strider/hal/lidar/packets.hpp"
#include "strider/hal/lidar/pcap.hpp"
#include "strider/hal/lidar/sweep.hpp"

namespace strider::hal::lidar {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Builder {
  std::vector<std::uint8_t> b;
  explicit Builder(std::size_t size = kPacketSize) : b(size, 0) {
    for (std::size_t k = 0; k < kBlocks; ++k) {
      b[k * 100] = 0xFF;
      b[k * 100 + 1] = 0xEE;
    }
  }
  void azimuth(std::size_t block, std::uint16_t az) {
    b[block * 100 + 2] = static_cast<std::uint8_t>(az);
    b[block * 100 + 3] = static_cast<std::uint8_t>(az >> 8);
  }
  void ret(std::size_t block, std::size_t seq, std::size_t laser, std::uint16_t raw,
           std::uint8_t refl) {
    const std::size_t o = block * 100 + 4 + (seq * 16 + laser) * 3;
    b[o] = static_cast<std::uint8_t>(raw);
    b[o + 1] = static_cast<std::uint8_t>(raw >> 8);
    b[o + 2] = refl;
  }
  // Evenly spaced azimuths from `start` by `step`.
  void sweep(std::uint16_t start, std::uint16_t step) {
    for (std::size_t k = 0; k < kBlocks; ++k)
      azimuth(k, static_cast<std::uint16_t>((start + k * step) % 36000));
  }
  void vlp16_tail(std::uint32_t usec, std::uint8_t mode = 0x37, std::uint8_t product = 0x22) {
    for (int i = 0; i < 4; ++i) b[1200 + i] = static_cast<std::uint8_t>(usec >> (8 * i));
    b[1204] = mode;
    b[1205] = product;
  }
};

std::vector<RawPoint> decode_ok(const std::vector<std::uint8_t>& bytes, const DecoderConfig& cfg,
                                PacketInfo& info) {
  std::vector<RawPoint> pts(kPointsPerPacket);
  std::size_t n = 0;
  EXPECT_EQ(decode_packet(bytes, cfg, info, pts, n), PacketError::kNone);
  pts.resize(n);
  return pts;
}

PacketError decode_err(const std::vector<std::uint8_t>& bytes, const DecoderConfig& cfg) {
  std::vector<RawPoint> pts(kPointsPerPacket);
  std::size_t n = 0;
  PacketInfo info;
  return decode_packet(bytes, cfg, info, pts, n);
}

TEST(LidarPackets, Vlp16BytesToPoints) {
  Builder p;
  p.sweep(100, 40);            // 1.00 deg, then 0.40 deg per block
  p.ret(0, 0, 0, 1000, 77);    // laser 0 (-15 deg), 2.000 m
  p.ret(0, 1, 0, 1000, 10);    // the block's second firing: half a block later
  p.ret(3, 1, 5, 2500, 200);   // block 3, sequence 1, laser 5 (+5 deg), 5.000 m
  p.ret(4, 0, 7, 0, 50);       // no return
  p.ret(5, 0, 9, 0xFFFF, 50);  // invalid
  p.vlp16_tail(1'234'567);
  DecoderConfig cfg;
  PacketInfo info;
  const std::vector<RawPoint> pts = decode_ok(p.b, cfg, info);
  ASSERT_EQ(pts.size(), 3U);
  EXPECT_TRUE(info.sensor_time_valid);
  EXPECT_EQ(info.sensor_time_ns, 1'234'567'000U);
  EXPECT_EQ(info.mode, ReturnMode::kStrongest);
  EXPECT_EQ(pts[0].azimuth, 100);
  EXPECT_FLOAT_EQ(pts[0].distance, 2.0F);
  EXPECT_EQ(pts[0].intensity, 77);
  EXPECT_EQ(pts[0].dt_ns, 0);
  EXPECT_EQ(pts[1].azimuth, 120);  // + 40 * 55.296 / 110.592
  EXPECT_EQ(pts[1].dt_ns, 55'296);
  // 220 + 40 * (55.296 + 5 * 2.304) / 110.592 = 220 + 24.17
  EXPECT_EQ(pts[2].azimuth, 244);
  EXPECT_EQ(pts[2].dt_ns, 3 * 110'592 + 55'296 + 5 * 2'304);
  EXPECT_FLOAT_EQ(pts[2].distance, 5.0F);
  EXPECT_FLOAT_EQ(elevation_deg(cfg, info, pts[0].ring), -15.0F);
  EXPECT_FLOAT_EQ(elevation_deg(cfg, info, pts[2].ring), 5.0F);
  EXPECT_FLOAT_EQ(nominal_elevation_deg(Model::kVlp16, 0, 0x22, 15), 15.0F);
  EXPECT_FLOAT_EQ(nominal_elevation_deg(Model::kVlp16, 0, 0x22, 14), -1.0F);
  // Strider's frame: azimuth clockwise on the wire becomes counter-clockwise.
  RawPoint east = pts[0];
  east.azimuth = 9000;  // 90 deg clockwise: the sensor's right
  const LidarPoint q = to_point(east, 0.0F);
  EXPECT_NEAR(q.x, 0.0F, 1e-5);
  EXPECT_NEAR(q.y, -2.0F, 1e-5);
  EXPECT_EQ(q.azimuth_centideg, 27000);
  const LidarPoint r = to_point(pts[0], -15.0F);
  EXPECT_NEAR(r.z, -2.0 * std::sin(15.0 * kPi / 180.0), 1e-5);
}

TEST(LidarPackets, WrapInsideAPacketAndBadSteps) {
  Builder p;
  p.sweep(35960, 40);  // 359.60, then 0.00 (wraps), 0.40 ...
  p.ret(0, 1, 0, 1000, 1);
  p.ret(1, 0, 0, 1000, 1);
  p.vlp16_tail(0);
  DecoderConfig cfg;
  PacketInfo info;
  std::vector<RawPoint> pts = decode_ok(p.b, cfg, info);
  ASSERT_EQ(pts.size(), 2U);
  EXPECT_EQ(pts[0].azimuth, 35980);  // interpolated across the wrap, not through 180 deg
  EXPECT_EQ(pts[1].azimuth, 0);
  // A step of zero or backwards: the neighbouring good step is used.
  Builder z;
  z.sweep(1000, 40);
  z.azimuth(5, z.b[4 * 100 + 2] | z.b[4 * 100 + 3] << 8);  // block 5 repeats block 4's azimuth
  z.ret(4, 1, 0, 500, 1);
  z.vlp16_tail(0);
  pts = decode_ok(z.b, cfg, info);
  ASSERT_EQ(pts.size(), 1U);
  EXPECT_EQ(pts[0].azimuth, 1000 + 4 * 40 + 20);
}

TEST(LidarPackets, RejectionsByKind) {
  DecoderConfig cfg;
  Builder good;
  good.sweep(0, 40);
  good.vlp16_tail(0);
  EXPECT_EQ(decode_err(good.b, cfg), PacketError::kNone);
  std::vector<std::uint8_t> shorter(good.b.begin(), good.b.end() - 1);
  EXPECT_EQ(decode_err(shorter, cfg), PacketError::kLength);
  std::vector<std::uint8_t> longer = good.b;
  longer.push_back(0);
  EXPECT_EQ(decode_err(longer, cfg), PacketError::kLength);
  Builder flag = good;
  flag.b[7 * 100 + 1] = 0xEF;  // one flag byte wrong is enough (a reference driver needs both)
  EXPECT_EQ(decode_err(flag.b, cfg), PacketError::kBlockFlag);
  Builder az = good;
  az.azimuth(3, 36000);
  EXPECT_EQ(decode_err(az.b, cfg), PacketError::kAzimuth);
  Builder mode = good;
  mode.b[1204] = 0x3A;
  EXPECT_EQ(decode_err(mode.b, cfg), PacketError::kReturnMode);
  Builder model = good;
  model.b[1205] = 0x28;  // a VLP-32C
  EXPECT_EQ(decode_err(model.b, cfg), PacketError::kModel);
  std::vector<std::uint8_t> difop(kPacketSize, 0);
  difop[0] = 0xA5;
  difop[1] = 0xFF;
  difop[2] = 0x00;
  difop[3] = 0x5A;
  EXPECT_EQ(decode_err(difop, cfg), PacketError::kDevicePacket);
  Builder late = good;
  late.vlp16_tail(3'600'000'001U);  // past the hour: not a time
  PacketInfo info;
  (void)decode_ok(late.b, cfg, info);
  EXPECT_FALSE(info.sensor_time_valid);
}

TEST(LidarPackets, DualReturnPairs) {
  Builder p;
  for (std::size_t k = 0; k < kBlocks; ++k)
    p.azimuth(k, static_cast<std::uint16_t>(500 + (k / 2) * 40));
  p.ret(0, 0, 0, 1000, 30);  // last return
  p.ret(1, 0, 0, 1500, 90);  // strongest: a different one
  p.ret(0, 0, 1, 2000, 60);  // only one return: both blocks identical
  p.ret(1, 0, 1, 2000, 60);
  p.ret(2, 1, 3, 800, 5);  // pair 1, second firing
  p.ret(3, 1, 3, 800, 5);
  p.vlp16_tail(0, 0x39);
  DecoderConfig cfg;
  PacketInfo info;
  std::vector<RawPoint> pts = decode_ok(p.b, cfg, info);
  EXPECT_EQ(info.mode, ReturnMode::kDual);
  // Block order: block 0 (last returns), block 1 (the strongest that differs), block 2.
  ASSERT_EQ(pts.size(), 4U);
  EXPECT_FLOAT_EQ(pts[0].distance, 2.0F);
  EXPECT_EQ(pts[0].return_index, 0);
  EXPECT_FLOAT_EQ(pts[1].distance, 4.0F);  // the identical pair, once
  EXPECT_FLOAT_EQ(pts[2].distance, 3.0F);
  EXPECT_EQ(pts[2].return_index, 1);
  EXPECT_EQ(pts[2].azimuth, pts[0].azimuth);  // pairs share the azimuth and the time
  EXPECT_EQ(pts[2].dt_ns, pts[0].dt_ns);
  EXPECT_FLOAT_EQ(pts[3].distance, 1.6F);
  EXPECT_EQ(pts[3].dt_ns, 110'592 + 55'296 + 3 * 2'304);  // pair 1: one block period
  EXPECT_EQ(pts[3].azimuth, 540 + 20 + 3);  // the step to the next pair (block + 2) is 40
  cfg.returns = ReturnFilter::kStrongest;
  pts = decode_ok(p.b, cfg, info);
  ASSERT_EQ(pts.size(), 3U);
  EXPECT_FLOAT_EQ(pts[0].distance, 4.0F);  // the identical pair: its one return
  EXPECT_FLOAT_EQ(pts[1].distance, 3.0F);  // the differing pair: only the strongest
  cfg.returns = ReturnFilter::kLast;
  pts = decode_ok(p.b, cfg, info);
  ASSERT_EQ(pts.size(), 3U);
  EXPECT_FLOAT_EQ(pts[0].distance, 2.0F);
}

TEST(LidarPackets, LeishenC16V3AndV4) {
  DecoderConfig cfg;
  cfg.model = Model::kC16;
  // v3: 1206 bytes, 2.5 mm, sub-second microseconds; the payload is exactly 1206 bytes, so a
  // read of "byte 1211" (a reference driver's stale byte) would be out of bounds under ASan.
  Builder v3;
  v3.sweep(0, 36);
  v3.ret(0, 1, 2, 1000, 9);
  for (int i = 0; i < 4; ++i) v3.b[1200 + i] = static_cast<std::uint8_t>(250'000U >> (8 * i));
  v3.b[1204] = 0x37;
  PacketInfo info;
  std::vector<RawPoint> pts = decode_ok(v3.b, cfg, info);
  EXPECT_EQ(info.version, 3);
  ASSERT_EQ(pts.size(), 1U);
  EXPECT_FLOAT_EQ(pts[0].distance, 2.5F);
  EXPECT_EQ(pts[0].dt_ns, 50'000 + 2 * 3'125);
  EXPECT_EQ(pts[0].azimuth, 18 + 2);  // block + diff / 32 * (16 + 2) = 36 * 18 / 32 = 20.25
  EXPECT_EQ(info.sensor_time_ns, 250'000'000U);
  EXPECT_FLOAT_EQ(elevation_deg(cfg, info, 2), -13.0F);
  // v4: 1212 bytes, 4 mm, UTC 12:34:56.5, model 0x10, elevations -16, 0, -14 ...
  Builder v4(kC16V4PacketSize);
  v4.sweep(0, 36);
  v4.ret(0, 0, 1, 1000, 9);
  v4.b[1203] = 12;
  v4.b[1204] = 34;
  v4.b[1205] = 56;
  v4.b[1206] = 0x1D;  // 500,000,000 ns big-endian = 0x1DCD6500
  v4.b[1207] = 0xCD;
  v4.b[1208] = 0x65;
  v4.b[1209] = 0x00;
  v4.b[1210] = 0x37;
  v4.b[1211] = 0x10;
  pts = decode_ok(v4.b, cfg, info);
  EXPECT_EQ(info.version, 4);
  ASSERT_EQ(pts.size(), 1U);
  EXPECT_FLOAT_EQ(pts[0].distance, 4.0F);
  EXPECT_EQ(info.sensor_time_ns, (12ULL * 3600 + 34 * 60 + 56) * 1'000'000'000ULL + 500'000'000ULL);
  EXPECT_FLOAT_EQ(elevation_deg(cfg, info, 1), 0.0F);
  EXPECT_FLOAT_EQ(elevation_deg(cfg, info, 0), -16.0F);
  v4.b[1211] = 0x20;  // a C32
  EXPECT_EQ(decode_err(v4.b, cfg), PacketError::kModel);
  v4.b[1211] = 0x10;
  v4.b[1210] = 0x41;
  EXPECT_EQ(decode_err(v4.b, cfg), PacketError::kReturnMode);
}

TEST(LidarPackets, DifopAnglesRpmAndRejections) {
  std::vector<float> angles(16);
  for (std::size_t i = 0; i < 16; ++i)
    angles[i] = nominal_elevation_deg(Model::kC16, 3, 0, i) + 0.37F;
  std::vector<std::uint8_t> d(kPacketSize);
  ASSERT_EQ(encode_difop(3, 600, angles, d), kPacketSize);
  // -15 + 0.37 = -14.63 deg = -1463 = 0xFA49 at byte 245: the whole 16-bit range is signed.
  EXPECT_EQ(d[245], 0xFA);
  EXPECT_EQ(d[246], 0x49);
  DeviceInfo info;
  ASSERT_EQ(decode_difop(d, 3, info), DifopError::kNone);
  EXPECT_EQ(info.rpm, 600);
  EXPECT_FLOAT_EQ(info.elevation_deg[0], -14.63F);
  EXPECT_FLOAT_EQ(info.elevation_deg[15], 15.37F);
  std::vector<std::uint8_t> bad = d;
  bad[0] = 0xA4;
  EXPECT_EQ(decode_difop(bad, 3, info), DifopError::kHeader);
  bad = d;
  bad[8] = bad[9] = 0;
  EXPECT_EQ(decode_difop(bad, 3, info), DifopError::kRpm);
  angles[4] += 2.0F;  // 2 deg off the nominal table
  ASSERT_EQ(encode_difop(3, 600, angles, bad), kPacketSize);
  EXPECT_EQ(decode_difop(bad, 3, info), DifopError::kAngles);
  EXPECT_EQ(decode_difop({d.data(), 1000}, 3, info), DifopError::kLength);
}

TEST(LidarPackets, EncoderRoundTrip) {
  for (const Model m : {Model::kVlp16, Model::kC16}) {
    for (const std::uint8_t version : {std::uint8_t{3}, std::uint8_t{4}}) {
      if (m == Model::kVlp16 && version == 4) continue;
      EncoderConfig ec{m, version, ReturnMode::kStrongest};
      std::vector<Firing> firings(firings_per_packet(ec.mode));
      for (std::size_t f = 0; f < firings.size(); ++f) {
        firings[f].azimuth = static_cast<std::uint16_t>((35900 + f * 20) % 36000);
        for (std::size_t l = 0; l < 16; ++l) {
          firings[f].distance[l] = l == 7 ? 0.0F : 1.0F + 0.1F * static_cast<float>(l + f);
          firings[f].intensity[l] = static_cast<std::uint8_t>(l * 10 + f);
        }
      }
      std::vector<std::uint8_t> bytes(kC16V4PacketSize);
      const std::size_t n = encode_packet(ec, firings, 7'000'000'000ULL, bytes);
      bytes.resize(n);
      DecoderConfig cfg;
      cfg.model = m;
      PacketInfo info;
      const std::vector<RawPoint> pts = decode_ok(bytes, cfg, info);
      ASSERT_EQ(pts.size(), firings.size() * 15);
      for (const RawPoint& p : pts) {
        const std::size_t f =
            p.block * 2 +
            (p.dt_ns % point_offset_ns(m, 1, 0, 0) >= point_offset_ns(m, 0, 1, 0) ? 1 : 0);
        EXPECT_NEAR(p.distance, firings[f].distance[p.ring], 0.003);
        EXPECT_EQ(p.intensity, firings[f].intensity[p.ring]);
      }
    }
  }
}

TEST(LidarPackets, TableConversionEqualsTheDirectOne) {
  core::Arena arena("t");
  PointConverter conv;
  ASSERT_TRUE(conv.init(arena));
  std::vector<float> el(16);
  for (std::size_t i = 0; i < 16; ++i) el[i] = nominal_elevation_deg(Model::kC16, 4, 0, i);
  conv.set_elevations(el);
  for (std::uint16_t az = 0; az < 36000; az += 7) {
    RawPoint p{az, static_cast<std::uint8_t>(az % 16), 10, 0, 0, 3.0F + az * 1e-3F, 0};
    const LidarPoint a = conv.convert(p);
    const LidarPoint b = to_point(p, el[p.ring]);
    ASSERT_NEAR(a.x, b.x, 1e-4);
    ASSERT_NEAR(a.y, b.y, 1e-4);
    ASSERT_NEAR(a.z, b.z, 1e-4);
    ASSERT_EQ(a.azimuth_centideg, b.azimuth_centideg);
  }
}

TEST(SweepAssembler, WrapLossAndReorder) {
  SweepAssembler s;
  using P = SweepAssembler::Place;
  EXPECT_EQ(s.place(35000), P::kCurrent);
  EXPECT_EQ(s.place(35900), P::kCurrent);
  EXPECT_EQ(s.place(30), P::kNext);     // the wrap
  EXPECT_EQ(s.place(30), P::kCurrent);  // the same point placed again
  EXPECT_EQ(s.place(35950), P::kLate);  // reordered across the wrap: dropped, not merged
  EXPECT_EQ(s.place(200), P::kCurrent);
  EXPECT_EQ(s.place(150), P::kCurrent);  // reordered inside the sweep
  EXPECT_EQ(s.place(20000), P::kCurrent);
  EXPECT_EQ(s.place(1200), P::kNext);  // packets lost around the wrap: still one cut
  EXPECT_EQ(s.sweeps(), 2U);
  EXPECT_EQ(s.late(), 1U);
  SweepAssembler cut(9000);  // cut at 90 deg
  EXPECT_EQ(cut.place(8000), P::kCurrent);
  EXPECT_EQ(cut.place(8999), P::kCurrent);
  EXPECT_EQ(cut.place(9001), P::kNext);
  EXPECT_EQ(cut.place(35999), P::kCurrent);
  EXPECT_EQ(cut.place(0), P::kCurrent);  // the wire's wrap is inside this sweep
}

TEST(Pcap, WrittenCaptureReadsBack) {
  const std::string path =
      (std::filesystem::temp_directory_path() / "strider_pcap_test.pcap").string();
  PcapWriter w;
  std::string error;
  ASSERT_TRUE(w.open(path, error)) << error;
  std::vector<std::uint8_t> payload(kPacketSize, 0x5A);
  std::uint32_t src = 0, dst = 0;
  ASSERT_TRUE(parse_ipv4("192.168.1.201", src));
  ASSERT_TRUE(parse_ipv4("192.168.1.102", dst));
  for (int i = 0; i < 3; ++i) {
    Datagram d;
    d.stamp_ns = 1'700'000'000'000'000'000LL + i * 1'200'000LL;
    d.src_ip = src;
    d.dst_ip = dst;
    d.src_port = 2368;
    d.dst_port = 2368;
    d.payload = payload;
    ASSERT_TRUE(w.write(d));
  }
  w.close();
  PcapReader r;
  ASSERT_TRUE(r.open(path, error)) << error;
  Datagram d;
  int n = 0;
  while (r.next(d)) {
    EXPECT_EQ(d.src_ip, src);
    EXPECT_EQ(d.dst_port, 2368);
    EXPECT_EQ(d.payload.size(), kPacketSize);
    EXPECT_EQ(d.stamp_ns, 1'700'000'000'000'000'000LL + n * 1'200'000LL);
    ++n;
  }
  EXPECT_EQ(n, 3);
  EXPECT_TRUE(r.error().empty());
  std::FILE* f = std::fopen(path.c_str(), "wb");
  std::fputs("not a capture at all, just text", f);
  std::fclose(f);
  PcapReader bad;
  EXPECT_FALSE(bad.open(path, error));
  EXPECT_NE(error.find("not a pcap"), std::string::npos);
  std::filesystem::remove(path);
  EXPECT_FALSE(parse_ipv4("192.168.1", src));
  EXPECT_FALSE(parse_ipv4("1.2.3.256", src));
}

}  // namespace
}  // namespace strider::hal::lidar
