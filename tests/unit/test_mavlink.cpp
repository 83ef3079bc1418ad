// MAVLink framing and the IMU driver: hand-built frames (CRC from an independent bitwise
// implementation), every bad input of drivers.md, and the driver's stream requests, time
// mapping, source choice and reconnection.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vector>

#include "memory_stream.hpp"
#include "strider/hal/mavlink/mavlink.hpp"
#include "strider/hal/mavlink/mavlink_imu.hpp"
#include "strider/hal/sim/sim_clock.hpp"

namespace strider::hal::mavlink {
namespace {

// CRC-16/MCRF4XX bit by bit (reflected 0x1021 = 0x8408), independent of the byte algorithm.
std::uint16_t crc_bitwise(const std::vector<std::uint8_t>& bytes) {
  std::uint16_t crc = 0xFFFF;
  for (const std::uint8_t b : bytes) {
    crc ^= b;
    for (int i = 0; i < 8; ++i) crc = (crc & 1) != 0 ? (crc >> 1) ^ 0x8408 : crc >> 1;
  }
  return crc;
}

// A v2 frame built by hand: header, payload as given (no trimming), CRC with CRC_EXTRA.
std::vector<std::uint8_t> frame_v2(std::uint8_t seq, std::uint8_t sys, std::uint8_t comp,
                                   std::uint32_t id, std::vector<std::uint8_t> payload,
                                   std::uint8_t crc_extra, std::uint8_t incompat = 0) {
  std::vector<std::uint8_t> f = {0xFD,
                                 static_cast<std::uint8_t>(payload.size()),
                                 incompat,
                                 0,
                                 seq,
                                 sys,
                                 comp,
                                 static_cast<std::uint8_t>(id),
                                 static_cast<std::uint8_t>(id >> 8),
                                 static_cast<std::uint8_t>(id >> 16)};
  f.insert(f.end(), payload.begin(), payload.end());
  std::vector<std::uint8_t> covered(f.begin() + 1, f.end());
  covered.push_back(crc_extra);
  const std::uint16_t crc = crc_bitwise(covered);
  f.push_back(static_cast<std::uint8_t>(crc));
  f.push_back(static_cast<std::uint8_t>(crc >> 8));
  if ((incompat & kIncompatSigned) != 0) f.insert(f.end(), kSignatureLength, 0xAB);
  return f;
}

std::vector<std::uint8_t> frame_v1(std::uint8_t seq, std::uint8_t sys, std::uint8_t comp,
                                   std::uint8_t id, std::vector<std::uint8_t> payload,
                                   std::uint8_t crc_extra) {
  std::vector<std::uint8_t> f = {0xFE, static_cast<std::uint8_t>(payload.size()), seq, sys, comp,
                                 id};
  f.insert(f.end(), payload.begin(), payload.end());
  std::vector<std::uint8_t> covered(f.begin() + 1, f.end());
  covered.push_back(crc_extra);
  const std::uint16_t crc = crc_bitwise(covered);
  f.push_back(static_cast<std::uint8_t>(crc));
  f.push_back(static_cast<std::uint8_t>(crc >> 8));
  return f;
}

// HEARTBEAT of an ArduPilot rover: custom_mode 0, type 10 (ground rover), autopilot 3, base_mode
// 0x51, status 4 (active), version 3.
std::vector<std::uint8_t> heartbeat_payload() {
  return {0, 0, 0, 0, 10, 3, 0x51, 4, 3};
}

std::vector<Frame> parse_all(Parser& p, const std::vector<std::uint8_t>& bytes) {
  std::vector<Frame> out;
  Frame scratch;
  p.feed(bytes, scratch, [&](const Frame& f) { out.push_back(f); });
  return out;
}

void append(std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
  a.insert(a.end(), b.begin(), b.end());
}

TEST(Mavlink, CrcCheckValue) {
  const std::uint8_t check[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(crc_calculate(check), 0x6F91);
  EXPECT_EQ(crc_bitwise({check, check + 9}), 0x6F91);
}

TEST(Mavlink, HandBuiltHeartbeatV2AndV1) {
  Parser p;
  std::vector<std::uint8_t> bytes = frame_v2(7, 1, 1, kHeartbeat, heartbeat_payload(), 50);
  append(bytes, frame_v1(8, 1, 1, kHeartbeat, heartbeat_payload(), 50));
  const std::vector<Frame> frames = parse_all(p, bytes);
  ASSERT_EQ(frames.size(), 2U);
  EXPECT_EQ(frames[0].version, 2);
  EXPECT_EQ(frames[1].version, 1);
  for (const Frame& f : frames) {
    const Heartbeat hb = decode_heartbeat(f);
    EXPECT_EQ(hb.type, 10);
    EXPECT_EQ(hb.autopilot, 3);
    EXPECT_EQ(hb.base_mode, 0x51);
    EXPECT_EQ(hb.system_status, 4);
    EXPECT_EQ(f.system_id, 1);
  }
  EXPECT_EQ(p.counters().frames, 2U);
  EXPECT_EQ(p.counters().v1_frames, 1U);
  EXPECT_EQ(p.counters().sequence_gaps, 0U);
}

TEST(Mavlink, EncoderTrimsZerosAndTheParserRestoresThem) {
  RawImu m;
  m.time_usec = 123456789;
  m.acc[0] = -981;
  m.gyro[2] = 17;  // the magnetometer, id and temperature stay zero: trimmed on the wire
  std::uint8_t payload[kMaxPayload] = {};
  const std::size_t len = pack(m, payload);
  EXPECT_EQ(len, 29U);
  std::uint8_t out[kMaxFrame];
  const std::size_t n = encode_v2(out, {3, 1, 1}, kRawImu, {payload, len});
  EXPECT_EQ(out[1], 19);  // up to the last non-zero byte, zgyro's low byte (offset 18)
  EXPECT_EQ(n, 10U + out[1] + 2U);
  Parser p;
  const std::vector<Frame> frames = parse_all(p, {out, out + n});
  ASSERT_EQ(frames.size(), 1U);
  const RawImu d = decode_raw_imu(frames[0]);
  EXPECT_EQ(d.time_usec, 123456789U);
  EXPECT_EQ(d.acc[0], -981);
  EXPECT_EQ(d.gyro[2], 17);
  EXPECT_EQ(d.mag[2], 0);
  EXPECT_EQ(d.temperature, 0);
}

TEST(Mavlink, ShortRawImuAsArduPilotSendsIt) {
  // drivers.md: RAW_IMU seen with len = 10 (minimum 26): the rest reads as zero.
  std::vector<std::uint8_t> payload = {1, 2, 3, 4, 0, 0, 0, 0, 0x10, 0x27};  // acc x = 10000
  Parser p;
  const std::vector<Frame> frames = parse_all(p, frame_v2(0, 1, 1, kRawImu, payload, 144));
  ASSERT_EQ(frames.size(), 1U);
  const RawImu d = decode_raw_imu(frames[0]);
  EXPECT_EQ(d.time_usec, 0x04030201U);
  EXPECT_EQ(d.acc[0], 10000);
  EXPECT_EQ(d.acc[1], 0);
  EXPECT_EQ(d.temperature, 0);
}

TEST(Mavlink, ResynchronisesFromTheByteAfterAFalseStart) {
  // Noise with an FD whose "length" swallows the real frame that follows: the parser must find
  // the real one inside the false frame once the false frame's CRC fails.
  std::vector<std::uint8_t> bytes = {
      0x00, 0x13, 0xFD, 0x40, 0x00, 0x00,
      0x01, 0x01, 0x01, 0x00, 0x00, 0x00};  // a false header claiming id 0, len 64
  append(bytes, frame_v2(1, 1, 1, kHeartbeat, heartbeat_payload(), 50));
  bytes.resize(bytes.size() + 64, 0x55);  // enough to complete the false frame
  append(bytes, frame_v2(2, 1, 1, kHeartbeat, heartbeat_payload(), 50));
  Parser p;
  const std::vector<Frame> frames = parse_all(p, bytes);
  ASSERT_EQ(frames.size(), 2U);
  EXPECT_EQ(frames[0].sequence, 1);
  EXPECT_EQ(frames[1].sequence, 2);
  EXPECT_GE(p.counters().crc_errors, 1U);
  EXPECT_GT(p.counters().bytes_discarded, 0U);
}

TEST(Mavlink, BadCrcUnknownIdsAndIncompatBitsAreCountedAndSkipped) {
  std::vector<std::uint8_t> bad = frame_v2(0, 1, 1, kHeartbeat, heartbeat_payload(), 50);
  bad[12] ^= 0x01;  // payload bit flip
  std::vector<std::uint8_t> bytes = bad;
  append(bytes, frame_v2(1, 1, 1, 12345, {1, 2, 3}, 0));                        // unknown id
  append(bytes, frame_v2(2, 1, 1, kHeartbeat, heartbeat_payload(), 50, 0x02));  // bad incompat
  append(bytes, frame_v2(3, 1, 1, kHeartbeat, heartbeat_payload(), 50));
  Parser p;
  const std::vector<Frame> frames = parse_all(p, bytes);
  ASSERT_EQ(frames.size(), 1U);
  EXPECT_EQ(frames[0].sequence, 3);
  EXPECT_GE(p.counters().crc_errors, 1U);
  EXPECT_GE(p.counters().unknown_messages, 1U);
  EXPECT_GE(p.counters().bad_incompat, 1U);
}

TEST(Mavlink, SignedFramesFollowTheConfiguration) {
  const std::vector<std::uint8_t> f =
      frame_v2(0, 1, 1, kHeartbeat, heartbeat_payload(), 50, kIncompatSigned);
  Parser refuse;
  EXPECT_TRUE(parse_all(refuse, f).empty());
  EXPECT_EQ(refuse.counters().signed_refused, 1U);
  ParserConfig cfg;
  cfg.accept_signed = true;
  Parser accept(cfg);
  const std::vector<Frame> frames = parse_all(accept, f);
  ASSERT_EQ(frames.size(), 1U);
  EXPECT_TRUE(frames[0].is_signed);
  // A frame after the signature is found: the 13 bytes were consumed, not scanned as noise.
  std::vector<std::uint8_t> two = f;
  append(two, frame_v2(1, 1, 1, kHeartbeat, heartbeat_payload(), 50));
  Parser again;
  EXPECT_EQ(parse_all(again, two).size(), 1U);
  EXPECT_EQ(again.counters().bytes_discarded, 0U);
}

TEST(Mavlink, LongerPayloadThanKnownIsAcceptedAndSequenceGapsCounted) {
  std::vector<std::uint8_t> payload = heartbeat_payload();
  payload.push_back(0x99);  // a newer definition's extension
  std::vector<std::uint8_t> bytes = frame_v2(10, 1, 1, kHeartbeat, payload, 50);
  append(bytes, frame_v2(14, 1, 1, kHeartbeat, heartbeat_payload(), 50));  // 3 lost
  append(bytes, frame_v2(0, 2, 1, kHeartbeat, heartbeat_payload(), 50));   // another system
  Parser p;
  EXPECT_EQ(parse_all(p, bytes).size(), 3U);
  EXPECT_EQ(p.counters().sequence_gaps, 3U);
}

TEST(Mavlink, ByteAtATimeEqualsOneBlock) {
  std::vector<std::uint8_t> bytes;
  for (int i = 0; i < 20; ++i) {
    append(bytes,
           frame_v2(static_cast<std::uint8_t>(i), 1, 1, kHeartbeat, heartbeat_payload(), 50));
    bytes.push_back(0xFD);  // a stray magic byte between frames
  }
  Parser whole, single;
  const std::size_t a = parse_all(whole, bytes).size();
  std::size_t b = 0;
  Frame f;
  for (const std::uint8_t byte : bytes) {
    if (single.push(byte, f)) ++b;
    while (single.next(f)) ++b;
  }
  EXPECT_EQ(a, 20U);
  EXPECT_EQ(b, 20U);
}

// ---------------------------------------------------------------------------- device time

TEST(DeviceClock, FollowsTheFastestPathAndADriftingClock) {
  DeviceClock dc;
  // The device clock runs 100 ppm slow against the host; delays are 1 ms plus spikes of 20 ms.
  core::TimeNs worst = 0;
  for (int i = 0; i < 20000; ++i) {
    const core::TimeNs host = core::from_seconds(10.0) + core::from_ms(5) * i;
    const auto device = static_cast<core::TimeNs>(
        static_cast<double>(host - core::from_seconds(10.0)) * (1.0 - 1e-4));
    const core::TimeNs delay = core::from_ms(1) + (i % 37 == 0 ? core::from_ms(20) : 0);
    const core::TimeNs mapped = dc.observe(device, host + delay);
    if (i > 100) worst = std::max(worst, std::abs(mapped - host - core::from_ms(1)));
  }
  // Over 100 s the clocks part by 10 ms; the estimate stays within 50 us of the fast path.
  EXPECT_LT(worst, core::from_us(50));
}

TEST(DeviceClock, UnwrapsCountersAndSeesRestarts) {
  DeviceClock dc(DeviceClockConfig{2e-4, core::from_ms(1 << 24), core::from_seconds(1.0)});
  const core::TimeNs wrap = core::from_ms(1 << 24);
  EXPECT_EQ(dc.unwrap(wrap - core::from_ms(10)), wrap - core::from_ms(10));
  EXPECT_EQ(dc.unwrap(core::from_ms(15)), wrap + core::from_ms(15));  // past the wrap
  EXPECT_EQ(dc.unwrap(core::from_ms(40)), wrap + core::from_ms(40));
  DeviceClock r;
  (void)r.observe(core::from_seconds(100.0), core::from_seconds(200.0));
  (void)r.observe(core::from_seconds(0.5), core::from_seconds(201.0));  // the device rebooted
  EXPECT_EQ(r.restarts(), 1U);
  EXPECT_EQ(r.to_host(core::from_seconds(1.5)), core::from_seconds(202.0));
}

// ---------------------------------------------------------------------------- the driver

struct FlightController {
  test::MemoryStream link;
  sim::SimClock clock{core::from_seconds(100.0)};
  std::uint8_t seq = 0;

  void send(std::uint32_t id, const std::uint8_t* payload, std::size_t len, std::uint8_t sys = 1) {
    std::uint8_t out[kMaxFrame];
    const std::size_t n = encode_v2(out, {seq++, sys, 1}, id, {payload, len});
    link.feed({out, n});
  }
  void heartbeat(std::uint8_t sys = 1, std::uint8_t type = 10) {
    Heartbeat hb;
    hb.type = type;
    hb.autopilot = 3;
    std::uint8_t p[kMaxPayload] = {};
    send(kHeartbeat, p, pack(hb, p), sys);
  }
  void highres(std::uint64_t usec, float ax) {
    HighresImu m;
    m.time_usec = usec;
    m.acc[0] = ax;
    m.acc[2] = -9.81F;
    m.gyro[1] = 0.5F;
    std::uint8_t p[kMaxPayload] = {};
    send(kHighresImu, p, pack(m, p));
  }
  void scaled(std::uint32_t ms) {
    ScaledImu m;
    m.time_boot_ms = ms;
    m.acc[2] = -1000;  // mG
    m.gyro[0] = 250;   // mrad/s
    std::uint8_t p[kMaxPayload] = {};
    send(kScaledImu, p, pack(m, p));
  }
  // COMMAND_LONGs the driver wrote.
  std::vector<CommandLong> commands() {
    Parser p;
    std::vector<CommandLong> out;
    Frame scratch;
    p.feed(link.sent, scratch, [&](const Frame& f) {
      if (f.message_id == kCommandLong) out.push_back(decode_command_long(f));
    });
    link.sent.clear();
    return out;
  }
};

// A driver on the simulated autopilot's link, once it has seen the autopilot's heartbeat.
struct ConnectedImu {
  explicit ConnectedImu(const MavlinkImuConfig& cfg = {}) : imu(cfg, fc.link, fc.clock) {}
  [[nodiscard]] bool connect() {
    if (!imu.init(arena)) return false;
    fc.heartbeat();
    imu.poll();
    return imu.connected();
  }
  FlightController fc;
  core::Arena arena{"t"};
  MavlinkImu imu;
};

TEST(MavlinkImu, RequestsStreamsAfterTheAutopilotsHeartbeat) {
  FlightController fc;
  core::Arena arena("t");
  MavlinkImu imu({}, fc.link, fc.clock);
  ASSERT_TRUE(imu.init(arena));
  fc.heartbeat(7, 6);  // a ground station: not a source
  imu.poll();
  EXPECT_FALSE(imu.connected());
  fc.heartbeat(1);
  imu.poll();
  EXPECT_TRUE(imu.connected());
  EXPECT_EQ(imu.system_id(), 1);
  const std::vector<CommandLong> cmds = fc.commands();
  ASSERT_EQ(cmds.size(), 2U);
  EXPECT_EQ(cmds[0].command, kCmdSetMessageInterval);
  EXPECT_EQ(cmds[0].param[0], static_cast<float>(kHighresImu));
  EXPECT_FLOAT_EQ(cmds[0].param[1], 5000.0F);  // 200 Hz in microseconds
  EXPECT_EQ(cmds[0].target_system, 1);
  EXPECT_EQ(cmds[1].param[0], static_cast<float>(kAttitude));
  // Unanswered, the request repeats; acknowledged, it stops.
  fc.clock.advance(core::from_seconds(1.1));
  imu.poll();
  EXPECT_EQ(fc.commands().size(), 2U);
  CommandAck ack{kCmdSetMessageInterval, 0};
  std::uint8_t p[kMaxPayload] = {};
  const std::size_t len = pack(ack, p);
  fc.send(kCommandAck, p, len);
  fc.send(kCommandAck, p, len);
  imu.poll();
  fc.clock.advance(core::from_seconds(1.1));
  fc.highres(1, 0.0F);  // keeps the link alive
  imu.poll();
  EXPECT_TRUE(fc.commands().empty());
  EXPECT_EQ(imu.counters().interval_acks, 2U);
}

TEST(MavlinkImu, SamplesMappedToHostTimeAndTheBestStreamKept) {
  ConnectedImu t;
  ASSERT_TRUE(t.connect());
  FlightController& fc = t.fc;
  MavlinkImu& imu = t.imu;
  // 12 samples at 200 Hz, each delivered 2 ms after it was taken, but sample 4 is held up for
  // 30 ms (the ones behind it then arrive in a burst). Every stamp must stay the capture time
  // plus the 2 ms floor: a late delivery does not drag the offset up (it may rise by the drift
  // allowance only, 200 ppm).
  std::vector<ImuSample> out(32);
  std::size_t n = 0;
  const core::TimeNs base = fc.clock.now();
  core::TimeNs deliver = base;
  std::vector<ImuSample> got;
  for (int i = 0; i < 12; ++i) {
    const core::TimeNs capture = base + core::from_ms(5) * i;
    deliver = std::max(deliver, capture + core::from_ms(i == 4 ? 30 : 2));
    fc.clock.sleep_until(deliver);
    const std::uint64_t usec = 1'000'000 + static_cast<std::uint64_t>(i) * 5000;
    fc.highres(usec, static_cast<float>(i));
    fc.scaled(static_cast<std::uint32_t>(usec / 1000));  // the same sample, a lesser message
    ASSERT_TRUE(imu.read(out, n).is_ok());
    ASSERT_EQ(n, 1U) << i;  // only HIGHRES_IMU
    got.push_back(out[0]);
  }
  EXPECT_EQ(imu.imu_message(), kHighresImu);
  for (int i = 0; i < 12; ++i) {
    EXPECT_FLOAT_EQ(got[i].accel[0], static_cast<float>(i));
    EXPECT_FLOAT_EQ(got[i].accel[2], -9.81F);
    EXPECT_FLOAT_EQ(got[i].gyro[1], 0.5F);
    const core::TimeNs expect = base + core::from_ms(5) * i + core::from_ms(2);
    EXPECT_NEAR(static_cast<double>(got[i].stamp - expect), 0.0, 20'000.0) << i;  // 20 us
  }
}

// The driver's thread preempted for 300 ms between taking the time and reading the link,
// while a sample arrives: its receive time must be taken after the read. Taken before, it would
// precede the sample's arrival, pull the minimum-offset filter 300 ms down, and stamp every
// later sample 300 ms early (the robot then saw a fresh IMU as stale for good).
TEST(MavlinkImu, APreemptionBeforeAReadDoesNotPullTheStampsEarly) {
  ConnectedImu t;
  ASSERT_TRUE(t.connect());
  FlightController& fc = t.fc;
  MavlinkImu& imu = t.imu;
  const core::TimeNs base = fc.clock.now();
  const auto usec = [&](core::TimeNs capture) {
    return 1'000'000 + static_cast<std::uint64_t>((capture - base) / core::kNsPerUs);
  };
  std::vector<ImuSample> out(32);
  std::size_t n = 0;
  // Each sample delivered 2 ms after it was taken; the stamp is the capture time plus that.
  const auto check = [&](const core::TimeNs& capture, const char* what) {
    ASSERT_TRUE(imu.read(out, n).is_ok()) << what;
    ASSERT_EQ(n, 1U) << what;
    EXPECT_NEAR(static_cast<double>(out[0].stamp - (capture + core::from_ms(2))), 0.0, 20'000.0)
        << what;
  };
  for (int i = 0; i < 4; ++i) {
    const core::TimeNs capture = fc.clock.now();
    fc.clock.advance(core::from_ms(2));
    fc.highres(usec(capture), 0.0F);
    check(capture, "steady");
    fc.clock.advance(core::from_ms(3));
  }
  core::TimeNs late = 0;
  fc.link.before_read = [&] {
    fc.clock.advance(core::from_ms(300));
    late = fc.clock.now() - core::from_ms(2);
    fc.highres(usec(late), 0.0F);
  };
  check(late, "read after the preemption");  // `late` is set by the hook, inside read
  for (int i = 0; i < 4; ++i) {
    fc.clock.advance(core::from_ms(3));
    const core::TimeNs capture = fc.clock.now();
    fc.clock.advance(core::from_ms(2));
    fc.highres(usec(capture), 0.0F);
    check(capture, "after");
  }
}

TEST(MavlinkImu, TimeBootMsWrapsAndScaledUnits) {
  MavlinkImuConfig cfg;
  cfg.imu_request = kScaledImu;
  ConnectedImu t(cfg);
  ASSERT_TRUE(t.connect());
  FlightController& fc = t.fc;
  MavlinkImu& imu = t.imu;
  std::vector<ImuSample> out(8);
  std::size_t n = 0;
  const std::uint32_t before_wrap = 0xFFFFFFFFU - 9;  // 49.7 days of uptime
  fc.scaled(before_wrap);
  ASSERT_TRUE(imu.read(out, n).is_ok());
  ASSERT_EQ(n, 1U);
  const core::TimeNs t0 = out[0].stamp;
  EXPECT_NEAR(out[0].accel[2], -9.80665F, 1e-4);
  EXPECT_NEAR(out[0].gyro[0], 0.25F, 1e-6);
  fc.clock.advance(core::from_ms(20));
  fc.scaled(10);  // 20 ms later, past the wrap
  ASSERT_TRUE(imu.read(out, n).is_ok());
  ASSERT_EQ(n, 1U);
  EXPECT_EQ(out[0].stamp - t0, core::from_ms(20));
  EXPECT_EQ(imu.counters().device_restarts, 0U);
}

TEST(MavlinkImu, ForeignSystemsNanAndSilenceHandled) {
  FlightController fc;
  core::Arena arena("t");
  MavlinkImu imu({}, fc.link, fc.clock);
  ASSERT_TRUE(imu.init(arena));
  fc.heartbeat(1);
  fc.heartbeat(2);  // a second vehicle on the link
  imu.poll();
  EXPECT_EQ(imu.system_id(), 1);
  EXPECT_EQ(imu.counters().foreign_frames, 1U);
  fc.highres(1000, std::nanf(""));
  std::vector<ImuSample> out(8);
  std::size_t n = 0;
  (void)imu.read(out, n);
  EXPECT_EQ(n, 0U);  // a NaN is not a sample
  // Silence: the link is closed and reopened after the back-off.
  const int opens = fc.link.opens;
  fc.clock.advance(core::from_seconds(2.5));
  imu.poll();
  EXPECT_FALSE(fc.link.is_open());
  EXPECT_EQ(imu.counters().silences, 1U);
  fc.clock.advance(core::from_seconds(0.5));
  imu.poll();
  EXPECT_TRUE(fc.link.is_open());
  EXPECT_EQ(fc.link.opens, opens + 1);
  // A read error (the flight controller rebooted, the USB port vanished) does the same.
  fc.link.fail_next_read = true;
  imu.poll();
  EXPECT_FALSE(fc.link.is_open());
  EXPECT_EQ(imu.counters().link_errors, 1U);
}

}  // namespace
}  // namespace strider::hal::mavlink
