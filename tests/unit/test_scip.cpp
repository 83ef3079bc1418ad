// Hokuyo SCIP 2.0: the encoding, sums and replies from hand-written bytes (the manual's examples
// and the UTM-30LX's real PP answer), every bad input of drivers.md, and the scanner driver
// against the simulated device: in memory for the state machine and its faults, and through a
// real pty pair for the tty transport.
#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "strider/hal/linux/byte_streams.hpp"
#include "strider/hal/linux/linux_clock.hpp"
#include "strider/hal/scip/scip.hpp"
#include "strider/hal/scip/scip_scanner.hpp"
#include "strider/hal/sim/sim_clock.hpp"
#include "strider/hal/sim/sim_scip.hpp"

namespace strider::hal::scip {
namespace {

std::vector<Reply> replies_of(const std::string& bytes, ReplyParser& rp, LineAssembler& la,
                              std::vector<std::string>* data = nullptr) {
  std::vector<Reply> out;
  for (const char c : bytes) {
    std::string_view line;
    Reply r;
    if (la.push(c, line) && rp.push(line, r)) {
      out.push_back(r);
      if (data != nullptr) {
        std::string d;
        for (std::size_t i = 0; i < r.line_count; ++i) d += std::string(r.line(i)) + "|";
        data->push_back(d);
      }
    }
  }
  return out;
}

TEST(Scip, EncodingAndSumsFromTheManual) {
  std::uint32_t v = 0;
  ASSERT_TRUE(decode("CB", v));
  EXPECT_EQ(v, 1234U);
  ASSERT_TRUE(decode("1Dh", v));
  EXPECT_EQ(v, 5432U);
  ASSERT_TRUE(decode("m2@0", v));
  EXPECT_EQ(v, 16'000'000U);
  EXPECT_FALSE(decode("1D\x7f", v));  // outside 0x30..0x6F
  EXPECT_FALSE(decode("/0", v));
  char out[4];
  encode(5432, 3, out);
  EXPECT_EQ(std::string(out, 3), "1Dh");
  EXPECT_EQ(checksum("00"), 'P');
  EXPECT_EQ(checksum("99"), 'b');
  EXPECT_TRUE(line_sum_ok("00P", false));
  EXPECT_TRUE(line_sum_ok("DMIN:23;7", true));  // the sum leaves out the ';'
  EXPECT_FALSE(line_sum_ok("DMIN:23;7", false));
  EXPECT_FALSE(line_sum_ok("DMIN:24;7", true));
}

TEST(Scip, LinesEndAtLfCrOrCrlfAndSplitReadsJoin) {
  LineAssembler la;
  std::vector<std::string> lines;
  const std::string bytes = "VV\r\n00P\rAB\n\nX";
  for (const char c : bytes) {
    std::string_view l;
    if (la.push(c, l)) lines.emplace_back(l);
  }
  ASSERT_EQ(lines.size(), 4U);
  EXPECT_EQ(lines[0], "VV");
  EXPECT_EQ(lines[1], "00P");
  EXPECT_EQ(lines[2], "AB");
  EXPECT_EQ(lines[3], "");
  std::string_view l;
  EXPECT_FALSE(la.push('Y', l));
  EXPECT_TRUE(la.push('\n', l));
  EXPECT_EQ(l, "XY");  // a line split across two reads
  for (int i = 0; i < 300; ++i) (void)la.push('A', l);
  EXPECT_FALSE(la.push('\n', l));  // too long: dropped whole
  EXPECT_EQ(la.too_long(), 1U);
  EXPECT_TRUE(la.push('\n', l));
  EXPECT_TRUE(l.empty());
}

// The UTM-30LX's PP answer, with the parameter-line sums as the sensor sends them.
std::string pp_reply(const char* scan = "SCAN:2400") {
  std::string r = "PP\n00P\n";
  const char* lines[] = {"MODL:UTM-30LX(Hokuyo Automatic Co.,Ltd.)",
                         "DMIN:23",
                         "DMAX:60000",
                         "ARES:1440",
                         "AMIN:0",
                         "AMAX:1080",
                         "AFRT:540",
                         scan};
  for (const char* l : lines) {
    if (l[0] == '\0') continue;
    r += std::string(l) + ";" + checksum(l) + "\n";
  }
  return r + "\n";
}

TEST(Scip, ParametersParsedAndUnusableOnesRefused) {
  ReplyParser rp;
  LineAssembler la;
  std::vector<Reply> r = replies_of(pp_reply(), rp, la);
  ASSERT_EQ(r.size(), 1U);
  EXPECT_EQ(r[0].kind, StatusKind::kOk);
  EXPECT_EQ(r[0].bad_sums, 0U);
  SensorModel m;
  ASSERT_TRUE(parse_parameters(r[0], m).is_ok());
  EXPECT_EQ(m.dmin, 23U);
  EXPECT_EQ(m.dmax, 60000U);
  EXPECT_EQ(m.ares, 1440U);
  EXPECT_EQ(m.amax, 1080U);
  EXPECT_EQ(m.afrt, 540U);
  EXPECT_EQ(m.scan_rpm, 2400U);
  EXPECT_STREQ(m.model, "UTM-30LX(Hokuyo Automatic Co.,Ltd.)");
  // SCAN:0 would divide by zero in a reference driver; here it is refused by name.
  r = replies_of(pp_reply("SCAN:0"), rp, la);
  ASSERT_EQ(r.size(), 1U);
  core::Status st = parse_parameters(r[0], m);
  EXPECT_FALSE(st.is_ok());
  EXPECT_NE(std::string(st.message()).find("SCAN"), std::string::npos);
  r = replies_of(pp_reply(""), rp, la);  // SCAN missing
  st = parse_parameters(r[0], m);
  EXPECT_NE(std::string(st.message()).find("SCAN"), std::string::npos);
  // A status of "0E" is not "0" (strtol would read it as OK).
  r = replies_of("PP\n0Ee\n\n", rp, la);
  ASSERT_EQ(r.size(), 1U);
  EXPECT_EQ(r[0].kind, StatusKind::kTimeAdjust);
  EXPECT_FALSE(parse_parameters(r[0], m).is_ok());
  r = replies_of("PP\n0X" + std::string(1, checksum("0X")) + "\n\n", rp, la);
  EXPECT_EQ(r[0].kind, StatusKind::kMalformed);
  r = replies_of("BM\n02R\n\nBM\n50" + std::string(1, checksum("50")) + "\n\n", rp, la);
  ASSERT_EQ(r.size(), 2U);
  EXPECT_EQ(r[0].kind, StatusKind::kOk);  // BM 02: the laser was already on
  EXPECT_EQ(r[1].kind, StatusKind::kHardware);
}

// A GD reply over `steps` values of 3 characters, 64 characters per line.
std::string gd_reply(const std::vector<std::uint32_t>& mm, std::uint32_t ts_ms) {
  std::string r = "GD0000" + std::string(4 - std::to_string(mm.size() - 1).size(), '0') +
                  std::to_string(mm.size() - 1) + "01\n00P\n";
  char ts[4];
  encode(ts_ms, 4, ts);
  r += std::string(ts, 4) + checksum({ts, 4}) + "\n";
  std::string data;
  for (const std::uint32_t v : mm) {
    char c[3];
    encode(v, 3, c);
    data.append(c, 3);
  }
  for (std::size_t off = 0; off < data.size(); off += 64) {
    const std::string line = data.substr(off, 64);
    r += line + checksum(line) + "\n";
  }
  return r + "\n";
}

TEST(Scip, ScanValuesWrapAcrossLinesAndBadOnesAreRefused) {
  SensorModel m;
  m.dmin = 23;
  m.dmax = 60000;
  std::vector<std::uint32_t> mm(70);
  for (std::size_t i = 0; i < mm.size(); ++i) mm[i] = 1000 + static_cast<std::uint32_t>(i) * 7;
  mm[3] = 10;     // below DMIN: an error code, not a range
  mm[4] = 60000;  // DMAX: no return
  ScanRequest req{0, 69, 1, 3, false};
  ReplyParser rp;
  LineAssembler la;
  std::vector<Reply> r = replies_of(gd_reply(mm, 16'000'000), rp, la);
  ASSERT_EQ(r.size(), 1U);
  std::vector<float> ranges(70);
  std::uint32_t ts = 0;
  ASSERT_EQ(decode_scan(r[0], req, m, ts, ranges, {}), ScanError::kNone);
  EXPECT_EQ(ts, 16'000'000U);
  EXPECT_FLOAT_EQ(ranges[0], 1.0F);
  EXPECT_FLOAT_EQ(ranges[21], 1.147F);  // the value split over lines 1 and 2 (chars 63..65)
  EXPECT_FLOAT_EQ(ranges[69], 1.483F);
  EXPECT_TRUE(std::isnan(ranges[3]));
  EXPECT_TRUE(std::isnan(ranges[4]));
  // Too many steps for the request, a bad sum, a character out of range, multi-echo.
  ScanRequest fewer{0, 59, 1, 3, false};
  EXPECT_EQ(decode_scan(r[0], fewer, m, ts, ranges, {}), ScanError::kLength);
  std::string bytes = gd_reply(mm, 5);
  const std::size_t second = bytes.find('\n', bytes.find('\n', bytes.find('\n') + 1) + 1) + 1;
  std::string bad_sum = bytes;
  bad_sum[second + 64] = static_cast<char>(bad_sum[second + 64] + 1);
  r = replies_of(bad_sum, rp, la);
  EXPECT_EQ(decode_scan(r[0], req, m, ts, ranges, {}), ScanError::kChecksum);
  std::string amp = gd_reply(std::vector<std::uint32_t>(70, 1000), 5);
  const std::size_t at = amp.find('\n', amp.find('\n', amp.find('\n') + 1) + 1) + 1;
  std::string line = amp.substr(at, 64);
  line[63] = '&';
  amp.replace(at, 65, line + checksum(line));
  r = replies_of(amp, rp, la);
  EXPECT_EQ(decode_scan(r[0], req, m, ts, ranges, {}), ScanError::kMultiEcho);
  std::string high = gd_reply(std::vector<std::uint32_t>(70, 1000), 5);
  line = high.substr(at, 64);
  line[10] = 'x';  // 0x78 > 0x6F
  high.replace(at, 65, line + checksum(line));
  r = replies_of(high, rp, la);
  EXPECT_EQ(decode_scan(r[0], req, m, ts, ranges, {}), ScanError::kCharacter);
}

// ---------------------------------------------------------------------------- the driver

// The device side in memory: the driver's writes reach the simulated sensor at once.
class DeviceLink final : public ByteStream {
 public:
  explicit DeviceLink(sim::SimScipDevice& d) : dev_(d) {}
  core::Status open() override {
    if (unplugged) return {core::StatusCode::kNotConnected, "no such device"};
    open_ = true;
    ++opens;
    return core::Status::ok();
  }
  void close() override { open_ = false; }
  [[nodiscard]] bool is_open() const override { return open_; }
  core::Status read(std::span<std::uint8_t> buf, std::size_t& n) override {
    n = 0;
    if (unplugged) return {core::StatusCode::kIoError, "EIO"};
    n = dev_.transmit(buf.subspan(0, std::min<std::size_t>(buf.size(), chunk)));
    return core::Status::ok();
  }
  core::Status write(std::span<const std::uint8_t> bytes) override {
    if (unplugged) return {core::StatusCode::kIoError, "EIO"};
    dev_.receive(bytes);
    return core::Status::ok();
  }
  bool unplugged = false;
  std::size_t chunk = 97;  // replies arrive in odd-sized pieces
  int opens = 0;

 private:
  sim::SimScipDevice& dev_;
  bool open_ = false;
};

class Ramp final : public sim::ScanSource {
 public:
  void scan(std::uint64_t index, std::span<std::uint32_t> mm,
            std::span<std::uint32_t> in) override {
    for (std::size_t i = 0; i < mm.size(); ++i) {
      mm[i] = 1000 + static_cast<std::uint32_t>(i) + static_cast<std::uint32_t>(index % 100);
      in[i] = 500;
    }
    mm[10] = 0;  // no return
  }
};

LaserScannerInfo utm30() {
  LaserScannerInfo i;
  i.steps = 1081;
  return i;
}

struct Bench {
  sim::SimClock clock{core::from_seconds(50.0)};
  Ramp ramp;
  sim::SimScipConfig dev_cfg;
  std::unique_ptr<sim::SimScipDevice> dev;
  std::unique_ptr<DeviceLink> link;
  core::Arena arena{"t"};
  std::unique_ptr<ScipScanner> scanner;
  std::vector<float> ranges = std::vector<float>(1081);

  explicit Bench(const sim::SimScipConfig& dc = {}, const ScipScannerConfig& sc = {})
      : dev_cfg(dc) {
    dev = std::make_unique<sim::SimScipDevice>(dev_cfg, clock, &ramp);
    link = std::make_unique<DeviceLink>(*dev);
    scanner = std::make_unique<ScipScanner>(sc, *link, clock);
    EXPECT_TRUE(scanner->init(arena, utm30()));
  }
  std::vector<float> intensities = std::vector<float>(1081);
  std::vector<core::TimeNs> cast_times;  // when the device cast each scan read
  // Runs for `seconds` in 1 ms steps; returns the scans read.
  int run(double seconds, std::vector<LaserScan>* got = nullptr) {
    int scans = 0;
    const core::TimeNs end = clock.now() + core::from_seconds(seconds);
    while (clock.now() < end) {
      clock.advance(core::from_ms(1));
      LaserScan s;
      s.ranges = ranges;
      s.intensities = intensities;
      if (scanner->read_scan(s).is_ok()) {
        ++scans;
        cast_times.push_back(dev->last_scan_time());
        if (got != nullptr) got->push_back(s);
      }
    }
    return scans;
  }
};

TEST(ScipScanner, ConnectsStreamsAndStampsTheFirstStep) {
  Bench b;
  std::vector<LaserScan> got;
  const int scans = b.run(1.0, &got);
  EXPECT_EQ(b.scanner->state(), ScipState::kStreaming);
  EXPECT_GE(scans, 30);  // 40 Hz, less the handshake
  EXPECT_STREQ(b.scanner->version().protocol, "SCIP 2.0");
  const LaserScannerInfo& info = b.scanner->info();
  EXPECT_EQ(info.steps, 1081U);
  EXPECT_NEAR(info.angle_min, -135.0 * M_PI / 180.0, 1e-6);
  EXPECT_NEAR(info.angle_increment, 0.25 * M_PI / 180.0, 1e-7);
  EXPECT_EQ(info.scan_period, core::from_ms(25));
  EXPECT_NEAR(info.range_min, 0.023F, 1e-6);
  // Values as the source made them; no return is NaN.
  EXPECT_GE(b.ranges[0], 1.0F);
  EXPECT_LT(b.ranges[0], 1.1F);
  for (std::size_t i = 1; i < 1081; ++i) {
    if (i == 10) continue;
    EXPECT_NEAR(b.ranges[i] - b.ranges[0], static_cast<float>(i) * 1e-3F, 1e-5) << i;
  }
  EXPECT_TRUE(std::isnan(b.ranges[10]));
  // Stamps: the sensor's timestamp mapped through the TM offset, moved from the rear to step 0
  // (a quarter turn less 90 deg: 3.125 ms); consecutive scans 25 ms apart.
  for (std::size_t i = 1; i < got.size(); ++i) {
    EXPECT_NEAR(static_cast<double>(got[i].stamp - got[i - 1].stamp), 25e6, 1.1e6);
  }
  EXPECT_NEAR(static_cast<double>(b.scanner->time_offset() - core::from_seconds(50.0)), 0.0, 1.1e6);
  // Each stamp is the host time the scan's ranges were taken (the device cast them then and
  // stamped its rear 3.125 ms before): the TM offset, the unwrap and the rear-to-step-0 shift
  // together, within the 1 ms resolution of the timestamp and the round trips.
  ASSERT_EQ(b.cast_times.size(), got.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_NEAR(static_cast<double>(got[i].stamp - b.cast_times[i]), 0.0, 1.6e6) << i;
  }
  const ScipCounters& c = b.scanner->counters();
  EXPECT_EQ(c.connects, 1U);
  EXPECT_EQ(c.bad_checksum + c.bad_length + c.bad_status + c.timeouts, 0U);
}

TEST(ScipScanner, StaleStreamScip11AndTimeAdjustAreRecovered) {
  sim::SimScipConfig stale;
  stale.start_streaming = true;  // an earlier run left MD going
  Bench a(stale);
  EXPECT_GT(a.run(1.0), 20);
  sim::SimScipConfig old;
  old.start_scip11 = true;
  Bench b(old);
  EXPECT_GT(b.run(1.0), 20);
  EXPECT_EQ(b.scanner->counters().scip11_switches, 1U);
  sim::SimScipConfig tm;
  tm.start_time_adjust = true;
  Bench c(tm);
  EXPECT_GT(c.run(1.0), 20);
  EXPECT_EQ(c.scanner->counters().time_adjust_exits, 1U);
}

TEST(ScipScanner, GarbageAndCorruptSumsAreCountedNotFatal) {
  Bench b;
  ASSERT_GT(b.run(0.5), 5);
  b.dev->corrupt_next_scans(2);
  EXPECT_GT(b.run(0.5), 15);
  const ScipCounters& c = b.scanner->counters();
  EXPECT_EQ(c.bad_checksum, 2U);
  EXPECT_EQ(c.restarts, 0U);  // two bad scans in a row stay under the restart threshold
  b.dev->inject_garbage(300);
  EXPECT_GT(b.run(1.0), 30);
  EXPECT_GE(c.bad_checksum + c.bad_length + c.bad_character + c.bad_status + c.stale_replies +
                c.lines_too_long,
            1U);
  b.dev->corrupt_next_scans(5);
  EXPECT_GT(b.run(1.0), 20);
  EXPECT_GE(b.scanner->counters().restarts, 1U);  // a run of them restarts the stream
}

TEST(ScipScanner, SilenceRebootUnplugAndBackOff) {
  Bench b;
  ASSERT_GT(b.run(0.5), 5);
  b.dev->set_silent(true);
  EXPECT_LE(b.run(5.0), 1);  // (one scan may be on its way)
  EXPECT_GE(b.scanner->counters().silences, 1U);
  EXPECT_GE(b.scanner->counters().link_lost, 1U);  // QT went unanswered: the link is reopened
  b.dev->set_silent(false);
  EXPECT_GT(b.run(2.0), 20);
  // A reboot ends the stream without a word.
  b.dev->reboot();
  EXPECT_GT(b.run(2.0), 20);
  EXPECT_GE(b.scanner->counters().connects, 3U);
  // Unplugged: read errors, reopen attempts with growing back-off, then back.
  b.link->unplugged = true;
  b.run(3.0);
  EXPECT_GE(b.scanner->counters().open_failures, 3U);
  EXPECT_LE(b.scanner->counters().open_failures, 6U);  // 0.2, 0.4, 0.8, 1.6 s ...
  b.link->unplugged = false;
  EXPECT_GT(b.run(6.0), 20);
}

TEST(ScipScanner, UnusableParametersStopWithTheirName) {
  sim::SimScipConfig bad;
  bad.model.ares = 1440;
  bad.model.scan_rpm = 0;  // SCAN:0
  bad.model.amax = 1080;
  bad.model.afrt = 540;
  bad.model.dmin = 23;
  bad.model.dmax = 60000;
  Bench b(bad);
  EXPECT_EQ(b.run(1.0), 0);
  EXPECT_NE(std::string(b.scanner->last_error()).find("SCAN"), std::string::npos);
  // A sensor with other steps than the robot file's is refused too.
  sim::SimScipConfig other;
  other.model = {};
  other.model.ares = 1024;
  other.model.amin = 44;
  other.model.amax = 725;
  other.model.afrt = 384;
  other.model.scan_rpm = 600;
  other.model.dmin = 20;
  other.model.dmax = 5600;
  Bench c(other);
  EXPECT_EQ(c.run(1.0), 0);
  EXPECT_NE(std::string(c.scanner->last_error()).find("robot file"), std::string::npos);
}

TEST(ScipScanner, TimestampWrapKeepsStampsMonotonic) {
  sim::SimScipConfig near;
  near.time_base_ms = (1U << 24) - 700;  // the 24-bit clock wraps 0.7 s after power-on
  Bench b(near);
  std::vector<LaserScan> got;
  b.run(2.0, &got);
  ASSERT_GT(got.size(), 40U);
  for (std::size_t i = 1; i < got.size(); ++i) {
    EXPECT_NEAR(static_cast<double>(got[i].stamp - got[i - 1].stamp), 25e6, 1.1e6) << i;
  }
  EXPECT_EQ(b.scanner->counters().timestamp_wraps, 1U);
}

TEST(ScipScanner, IntensityWithMe) {
  ScipScannerConfig cfg;
  cfg.intensity = true;
  Bench b({}, cfg);
  EXPECT_GT(b.run(1.0), 30);
  EXPECT_TRUE(b.scanner->info().has_intensities);
  EXPECT_FLOAT_EQ(b.intensities[0], 500.0F);  // what the source put there
  EXPECT_FLOAT_EQ(b.intensities[1080], 500.0F);
  EXPECT_GE(b.ranges[5], 1.0F);
  EXPECT_EQ(b.scanner->counters().bad_length, 0U);
}

TEST(ScipScanner, PolledGdScans) {
  ScipScannerConfig cfg;
  cfg.continuous = false;
  Bench b({}, cfg);
  EXPECT_GT(b.run(1.0), 100);  // GD answers at once: as fast as the loop asks
  EXPECT_EQ(b.scanner->counters().bad_length, 0U);
}

TEST(ScipScanner, OverTcpAsAnEthernetModel) {
  // A TCP server on loopback plays the Ethernet Hokuyo (port 10940 on the real one).
  const int server = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  ASSERT_GE(server, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  ASSERT_EQ(::bind(server, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  ASSERT_EQ(::listen(server, 1), 0);
  ASSERT_EQ(::getsockname(server, reinterpret_cast<sockaddr*>(&a), &len), 0);
  linux_backend::LinuxClock clock;
  Ramp ramp;
  sim::SimScipDevice dev({}, clock, &ramp);
  linux_backend::TcpStream link("127.0.0.1", ntohs(a.sin_port));
  core::Arena arena("t");
  ScipScanner scanner({}, link, clock);
  ASSERT_TRUE(scanner.init(arena, utm30()));
  std::vector<float> ranges(1081);
  scanner.poll();  // connects (the backlog accepts it before accept() runs)
  const int peer = ::accept4(server, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
  ASSERT_GE(peer, 0);
  int scans = 0;
  std::uint8_t buf[8192];
  const core::TimeNs end = clock.now() + core::from_seconds(1.5);
  while (clock.now() < end) {
    for (;;) {
      const ssize_t n = ::read(peer, buf, sizeof buf);
      if (n <= 0) break;
      dev.receive({buf, static_cast<std::size_t>(n)});
    }
    const std::size_t out = dev.transmit(buf);
    if (out > 0) {
      ASSERT_EQ(::send(peer, buf, out, MSG_NOSIGNAL), static_cast<ssize_t>(out));
    }
    usleep(500);
    LaserScan s;
    s.ranges = ranges;
    if (scanner.read_scan(s).is_ok()) ++scans;
  }
  EXPECT_GT(scans, 25);
  EXPECT_EQ(scanner.state(), ScipState::kStreaming);
  // The sensor closes the connection (a power cycle): the driver sees the end and reconnects.
  ::close(peer);
  for (int i = 0; i < 100 && scanner.counters().link_lost == 0; ++i) {
    usleep(1000);
    scanner.poll();
  }
  EXPECT_EQ(scanner.counters().link_lost, 1U);
  ::close(server);
}

TEST(ScipScanner, ThroughAPtyWithTheTtyTransport) {
  const int master = posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (master < 0) GTEST_SKIP() << "no pseudo terminals here";
  ASSERT_EQ(grantpt(master), 0);
  ASSERT_EQ(unlockpt(master), 0);
  const std::string slave = ptsname(master);
  linux_backend::LinuxClock clock;  // real time: the tty's own latency is part of the test
  Ramp ramp;
  sim::SimScipDevice dev({}, clock, &ramp);
  linux_backend::SerialPort port(slave, 115200);
  core::Arena arena("t");
  ScipScanner scanner({}, port, clock);
  ASSERT_TRUE(scanner.init(arena, utm30()));
  std::vector<float> ranges(1081);
  int scans = 0;
  std::uint8_t buf[4096];
  const core::TimeNs end = clock.now() + core::from_seconds(2.0);
  while (clock.now() < end) {
    // The device end of the pty: commands in, replies and scans out.
    for (;;) {
      const ssize_t n = ::read(master, buf, sizeof buf);
      if (n <= 0) break;
      dev.receive({buf, static_cast<std::size_t>(n)});
    }
    const std::size_t out = dev.transmit(buf);
    if (out > 0) {
      ASSERT_EQ(::write(master, buf, out), static_cast<ssize_t>(out));
    }
    usleep(500);
    LaserScan s;
    s.ranges = ranges;
    if (scanner.read_scan(s).is_ok()) ++scans;
  }
  EXPECT_GT(scans, 40);  // 2 s at 40 Hz, less the handshake
  EXPECT_EQ(scanner.state(), ScipState::kStreaming);
  // The device vanishes: the tty reports it and the driver closes and retries.
  ::close(master);
  for (int ms = 0; ms < 50; ++ms) {
    usleep(1000);
    scanner.poll();
  }
  EXPECT_NE(scanner.state(), ScipState::kStreaming);
  EXPECT_GE(scanner.counters().link_lost + scanner.counters().silences, 1U);
}

}  // namespace
}  // namespace strider::hal::scip
