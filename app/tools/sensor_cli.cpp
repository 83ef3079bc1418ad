#include "sensor_cli.hpp"

#include "ffs_gadget.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include "linux_backend.hpp"
#include "strider/app/config.hpp"
#include "strider/core/arena.hpp"
#include "strider/core/log.hpp"
#include "strider/hal/jpeg/jpeg.hpp"
#include "strider/hal/lidar/packets.hpp"
#include "strider/hal/linux/byte_streams.hpp"
#include "strider/hal/linux/linux_clock.hpp"
#include "strider/hal/linux/pty.hpp"
#include "strider/hal/linux/thread_priority.hpp"
#include "strider/hal/linux/udp_lidar.hpp"
#include "strider/hal/linux/usb.hpp"
#include "strider/hal/linux/v4l2_capture.hpp"
#include "strider/hal/linux/v4l2_rgbd.hpp"
#include "strider/hal/mavlink/mavlink_imu.hpp"
#include "strider/hal/scip/scip_scanner.hpp"
#include "strider/hal/sim/sim_body.hpp"
#include "strider/hal/sim/sim_scip.hpp"
#include "strider/hal/sim/sim_wire.hpp"

namespace strider::app {

namespace {

constexpr const char* kCheckUsage =
    "usage: strider sensor-check scip (--device TTY [--baud N] | --tcp HOST:PORT |\n"
    "                                  --usb VID:PID[:SERIAL] [--usb-reset]) [--steps N]\n"
    "                                 [--intensity] [--seconds S]\n"
    "       strider sensor-check mavlink (--device TTY [--baud N] | --udp PORT) [--seconds S]\n"
    "       strider sensor-check lidar --model vlp16|c16 [--port N] [--device-port N]\n"
    "                                  [--source IP] [--seconds S]\n"
    "       strider sensor-check camera --device /dev/videoN [--format YUYV|MJPG|Z16|Y16]\n"
    "                                   [--width W] [--height H] [--seconds S] [--vivid-faults]\n"
    "       strider sensor-check rgbd --device COLOUR_NODE [--format YUYV|MJPG] [--depth "
    "DEPTH_NODE]\n"
    "                                 [--depth-format Z16|Y16] [--width W] [--height H]\n"
    "                                 [--pair-ms MS] [--seconds S]\n"
    "       strider sensor-check usb --usb VID[:PID[:SERIAL]] [--usb-reset] [--watch S]\n"
    "       strider sensor-check robot --robot FILE --sensor NAME [--seconds S]\n"
    "\n"
    "Reads the sensor with Strider's own driver for S seconds (default 5) and prints its\n"
    "identity, its rate and every failure counter (docs/sensors.md). Exit 0 when data came,\n"
    "1 when none did (the last error is named), 2 for bad options.\n"
    "  scip     a Hokuyo: USB tty (/dev/serial/by-id/... or /dev/ttyACM0) or an Ethernet model\n"
    "           (192.168.0.10:10940); --steps 0 (default) takes the sensor's AMIN..AMAX;\n"
    "           --usb reads the CDC data interface's bulk endpoints with libusb (cdc_acm is\n"
    "           detached meanwhile), --usb-reset resets the port first (a wedged sensor)\n"
    "  mavlink  a flight controller's IMU: serial (default 921600 baud) or UDP (listen port)\n"
    "  lidar    a VLP-16 / C16 on UDP (default port 2368; C16 DIFOP on --device-port 2369)\n"
    "  camera   a V4L2 capture node streaming with mmap (default YUYV 640x480); MJPG frames are\n"
    "           decoded too. --vivid-faults drives the vivid test driver's error injection\n"
    "           (error frames, dropped buffers, a disconnect) while it streams\n"
    "  rgbd     the RGB-D camera: YUYV or MJPG colour converted to BGR, a Z16 / Y16 depth node\n"
    "           paired with it by timestamp within --pair-ms (default 10); prints the hand-off\n"
    "           latency (DQBUF of a pair's later frame to both images in the consumer's buffers)\n"
    "  usb      the USB devices that match (hex ids, e.g. 15d1:0000 for a Hokuyo) with their\n"
    "           /dev nodes; --usb-reset resets the first; --watch counts arrivals and removals\n"
    "           for S seconds (kernel uevents)\n"
    "  robot    the sensor NAME (coronal_lidar, horizontal_lidar, spinning_lidar, imu, rgbd) of a\n"
    "           robot file whose backend is linux, at the link its keys give\n";

constexpr const char* kSimUsage =
    "usage: strider sim-sensor scip [--tty PATH | --ffs DIR] [--seconds S] [--rt-priority N]\n"
    "       strider sim-sensor mavlink [--tty PATH] [--seconds S] [--rt-priority N]\n"
    "       strider sim-sensor lidar --to HOST:PORT [--model c16|vlp16] [--seconds S]\n"
    "\n"
    "A simulated sensor on a real link until S seconds pass (default: until SIGINT / SIGTERM):\n"
    "  scip     a UTM-30LX speaking SCIP 2.0 in a 4 x 6 m room, on a new pty (its path printed\n"
    "           as `sim-sensor scip pty=PATH`), on --tty (a USB gadget's /dev/ttyGS0), or as a\n"
    "           FunctionFS gadget function mounted at --ffs DIR (a vendor interface with a bulk\n"
    "           pair; bind the gadget to its UDC once DIR/ep1 exists)\n"
    "  mavlink  a flight controller at rest: HEARTBEAT, and HIGHRES_IMU / ATTITUDE once asked\n"
    "  lidar    a spinning lidar at 600 rpm in a round room of 5 m, sending data packets\n";

int usage(std::FILE* err, const char* cmd, const std::string& what) {
  std::fprintf(err, "strider %s: %s (see `strider %s --help`)\n", cmd, what.c_str(), cmd);
  return 2;
}

bool number(const char* v, double lo, double hi, double& out) {
  char* end = nullptr;
  const double d = std::strtod(v, &end);
  if (end == v || *end != '\0' || !(d >= lo && d <= hi)) return false;
  out = d;
  return true;
}

bool host_port(const std::string& v, std::string& host, std::uint16_t& port) {
  const std::size_t colon = v.rfind(':');
  double p = 0;
  if (colon == std::string::npos || colon == 0 || !number(v.c_str() + colon + 1, 1, 65535, p))
    return false;
  host = v.substr(0, colon);
  port = static_cast<std::uint16_t>(p);
  return true;
}

bool stopped(const CliSignals& s) {
  return s.stop_request != nullptr && *s.stop_request != 0;
}

struct Options {
  std::string device, tcp, source, model = "c16", tty, to, usb, ffs, robot, sensor;
  bool usb_reset = false;
  double watch = 0;
  double baud = 0, seconds = 5.0, steps = 0, udp = 0, port = hal::lidar::kDefaultDataPort;
  double device_port = 0;
  double rt_priority = 0;  // sim-sensor: SCHED_FIFO priority (0: normal scheduling)
  bool intensity = false;
  bool seconds_given = false;
  bool vivid_faults = false;
  std::string format = "YUYV";
  std::string depth, depth_format = "Z16";
  double width = 640, height = 480, pair_ms = 10;
};

// Parses the options after the kind; returns 0 or the usage exit code.
int parse(int argc, const char* const* argv, const char* cmd, std::FILE* out, std::FILE* err,
          Options& o, bool& help) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      help = true;
      std::fputs(std::string(cmd) == "sensor-check" ? kCheckUsage : kSimUsage, out);
      return 0;
    }
    if (a == "--intensity") {
      o.intensity = true;
      continue;
    }
    if (a == "--vivid-faults") {
      o.vivid_faults = true;
      continue;
    }
    if (a == "--usb-reset") {
      o.usb_reset = true;
      continue;
    }
    const char* v = i + 1 < argc ? argv[i + 1] : nullptr;
    if (v == nullptr) return usage(err, cmd, a + " needs a value");
    ++i;
    if (a == "--device") {
      o.device = v;
    } else if (a == "--tcp") {
      o.tcp = v;
    } else if (a == "--usb") {
      o.usb = v;
    } else if (a == "--ffs") {
      o.ffs = v;
    } else if (a == "--robot") {
      o.robot = v;
    } else if (a == "--sensor") {
      o.sensor = v;
    } else if (a == "--watch") {
      if (!number(v, 0.1, 3600, o.watch)) return usage(err, cmd, "--watch needs 0.1..3600 s");
    } else if (a == "--source") {
      o.source = v;
    } else if (a == "--model") {
      o.model = v;
    } else if (a == "--tty") {
      o.tty = v;
    } else if (a == "--to") {
      o.to = v;
    } else if (a == "--baud") {
      unsigned constant = 0;
      if (!number(v, 1, 4e6, o.baud) ||
          !hal::linux_backend::baud_constant(static_cast<std::uint32_t>(o.baud), constant)) {
        return usage(err, cmd, "--baud needs a standard rate (9600 ... 3000000)");
      }
    } else if (a == "--seconds") {
      if (!number(v, 0.1, 1e6, o.seconds))
        return usage(err, cmd, "--seconds needs a number in [0.1, 1e6]");
      o.seconds_given = true;
    } else if (a == "--rt-priority") {
      if (!number(v, 1, 99, o.rt_priority)) return usage(err, cmd, "--rt-priority needs 1..99");
    } else if (a == "--steps") {
      if (!number(v, 0, 1440, o.steps)) return usage(err, cmd, "--steps needs 0..1440");
    } else if (a == "--udp") {
      if (!number(v, 1, 65535, o.udp)) return usage(err, cmd, "--udp needs a port 1..65535");
    } else if (a == "--port") {
      if (!number(v, 1, 65535, o.port)) return usage(err, cmd, "--port needs 1..65535");
    } else if (a == "--format") {
      o.format = v;
    } else if (a == "--depth") {
      o.depth = v;
    } else if (a == "--depth-format") {
      o.depth_format = v;
    } else if (a == "--pair-ms") {
      if (!number(v, 0.1, 1000, o.pair_ms)) return usage(err, cmd, "--pair-ms needs 0.1..1000");
    } else if (a == "--width") {
      if (!number(v, 16, 8192, o.width)) return usage(err, cmd, "--width needs 16..8192");
    } else if (a == "--height") {
      if (!number(v, 16, 8192, o.height)) return usage(err, cmd, "--height needs 16..8192");
    } else if (a == "--device-port") {
      if (!number(v, 1, 65535, o.device_port))
        return usage(err, cmd, "--device-port needs 1..65535");
    } else {
      return usage(err, cmd, "unknown option '" + a + "'");
    }
  }
  return 0;
}

std::string error_of(const hal::ByteStream& link) {
  if (const auto* u = dynamic_cast<const hal::linux_backend::UsbBulkStream*>(&link))
    return u->error();
  const auto* fd = dynamic_cast<const hal::linux_backend::FdStream*>(&link);
  return fd != nullptr ? fd->error() : std::string();
}

// ---------------------------------------------------------------------------- checks

int check_scip(const Options& o, std::FILE* out, std::FILE* err, const CliSignals& signals) {
  std::optional<hal::linux_backend::SerialPort> serial;
  std::optional<hal::linux_backend::TcpStream> tcp;
  std::optional<hal::linux_backend::UsbBulkStream> usb;
  hal::ByteStream* link = nullptr;
  if (static_cast<int>(!o.device.empty()) + static_cast<int>(!o.tcp.empty()) +
          static_cast<int>(!o.usb.empty()) !=
      1)
    return usage(err, "sensor-check", "scip needs one of --device TTY, --tcp HOST:PORT, --usb ID");
  if (!o.usb.empty()) {
    hal::linux_backend::UsbBulkConfig uc;
    if (!hal::linux_backend::parse_usb_match(o.usb, uc.match) || uc.match.any_product)
      return usage(err, "sensor-check", "--usb needs VID:PID[:SERIAL] in hex (15d1:0000)");
    uc.reset_on_open = o.usb_reset;
    link = &usb.emplace(uc);
  } else if (!o.device.empty()) {
    link = &serial.emplace(o.device, o.baud > 0 ? static_cast<std::uint32_t>(o.baud) : 115200);
  } else {
    std::string host;
    std::uint16_t port = 0;
    if (!host_port(o.tcp, host, port)) return usage(err, "sensor-check", "--tcp needs HOST:PORT");
    link = &tcp.emplace(host, port);
  }
  hal::linux_backend::LinuxClock clock;
  core::Arena arena("sensor-check");
  hal::scip::ScipScannerConfig cfg;
  cfg.expected_steps = static_cast<std::uint32_t>(o.steps);
  cfg.intensity = o.intensity;
  hal::scip::ScipScanner scanner(cfg, *link, clock);
  hal::LaserScannerInfo info;
  info.steps =
      o.steps > 0 ? static_cast<std::uint32_t>(o.steps) : hal::sim::SimScipDevice::kMaxSteps;
  if (!scanner.init(arena, info)) {
    std::fprintf(err, "strider sensor-check: scanner buffers\n");
    return 1;
  }
  std::vector<float> ranges(info.steps), intensities(info.steps);
  std::uint64_t scans = 0, returns = 0, invalid = 0;
  core::TimeNs first = -1, last = -1;
  const core::TimeNs end = clock.now() + core::from_seconds(o.seconds);
  while (clock.now() < end && !stopped(signals)) {
    hal::LaserScan s;
    s.ranges = ranges;
    s.intensities = intensities;
    if (scanner.read_scan(s).is_ok()) {
      ++scans;
      if (first < 0) first = s.stamp;
      last = s.stamp;
      for (std::uint32_t i = 0; i < s.count; ++i) {
        ++returns;
        if (std::isnan(ranges[i])) ++invalid;
      }
    }
    usleep(1000);
  }
  const hal::scip::VersionInfo& v = scanner.version();
  const hal::scip::SensorModel& m = scanner.model();
  const hal::scip::ScipCounters& c = scanner.counters();
  std::fprintf(
      out,
      "scip state=%s vendor=\"%s\" product=\"%s\" firmware=\"%s\" protocol=\"%s\" serial=\"%s\"\n",
      hal::scip::to_string(scanner.state()), v.vendor, v.product, v.firmware, v.protocol, v.serial);
  std::fprintf(
      out, "scip model=\"%s\" dmin_mm=%u dmax_mm=%u ares=%u amin=%u amax=%u afrt=%u scan_rpm=%u\n",
      m.model, m.dmin, m.dmax, m.ares, m.amin, m.amax, m.afrt, m.scan_rpm);
  const double span = last > first ? core::to_seconds(last - first) : 0.0;
  std::fprintf(
      out,
      "scip scans=%llu rate_hz=%.2f invalid_share=%.3f time_offset_ms=%.3f bad_checksum=%llu "
      "bad_length=%llu bad_character=%llu bad_timestamp=%llu bad_status=%llu stale_replies=%llu "
      "timeouts=%llu silences=%llu restarts=%llu link_lost=%llu open_failures=%llu "
      "scip11_switches=%llu time_adjust_exits=%llu connects=%llu\n",
      static_cast<unsigned long long>(scans),
      span > 0 ? static_cast<double>(scans - 1) / span : 0.0,
      returns > 0 ? static_cast<double>(invalid) / static_cast<double>(returns) : 0.0,
      static_cast<double>(scanner.time_offset()) * 1e-6,
      static_cast<unsigned long long>(c.bad_checksum),
      static_cast<unsigned long long>(c.bad_length),
      static_cast<unsigned long long>(c.bad_character),
      static_cast<unsigned long long>(c.bad_timestamp),
      static_cast<unsigned long long>(c.bad_status),
      static_cast<unsigned long long>(c.stale_replies), static_cast<unsigned long long>(c.timeouts),
      static_cast<unsigned long long>(c.silences), static_cast<unsigned long long>(c.restarts),
      static_cast<unsigned long long>(c.link_lost),
      static_cast<unsigned long long>(c.open_failures),
      static_cast<unsigned long long>(c.scip11_switches),
      static_cast<unsigned long long>(c.time_adjust_exits),
      static_cast<unsigned long long>(c.connects));
  if (usb) {
    const hal::linux_backend::UsbBulkCounters& u = usb->counters();
    std::fprintf(out,
                 "scip usb port=%s opens=%llu resets=%llu transfers=%llu transfer_errors=%llu "
                 "overflow_bytes=%llu disconnects=%llu\n",
                 usb->device().port_path.c_str(), static_cast<unsigned long long>(u.opens),
                 static_cast<unsigned long long>(u.resets),
                 static_cast<unsigned long long>(u.transfers),
                 static_cast<unsigned long long>(u.transfer_errors),
                 static_cast<unsigned long long>(u.overflow_bytes),
                 static_cast<unsigned long long>(u.disconnects));
  }
  if (scans == 0) {
    const std::string detail = error_of(*link);
    std::fprintf(err, "strider sensor-check: no scans from the scanner: %s%s%s\n",
                 scanner.last_error(), detail.empty() ? "" : ": ", detail.c_str());
    return 1;
  }
  return 0;
}

int check_mavlink(const Options& o, std::FILE* out, std::FILE* err, const CliSignals& signals) {
  std::optional<hal::linux_backend::SerialPort> serial;
  std::optional<hal::linux_backend::UdpStream> udp;
  hal::ByteStream* link = nullptr;
  if (!o.device.empty() == (o.udp > 0))
    return usage(err, "sensor-check", "mavlink needs --device TTY or --udp PORT");
  if (!o.device.empty()) {
    link = &serial.emplace(o.device, o.baud > 0 ? static_cast<std::uint32_t>(o.baud) : 921600);
  } else {
    link = &udp.emplace(std::string(), static_cast<std::uint16_t>(o.udp));
  }
  hal::linux_backend::LinuxClock clock;
  core::Arena arena("sensor-check");
  hal::mavlink::MavlinkImuConfig cfg;
  cfg.queue = 1024;
  hal::mavlink::MavlinkImu imu(cfg, *link, clock);
  if (!imu.init(arena)) return 1;
  std::vector<hal::ImuSample> samples(256);
  std::uint64_t n_total = 0;
  double accel_norm = 0;
  core::TimeNs first = -1, last = -1;
  const core::TimeNs end = clock.now() + core::from_seconds(o.seconds);
  while (clock.now() < end && !stopped(signals)) {
    std::size_t n = 0;
    if (imu.read(samples, n).is_ok()) {
      for (std::size_t i = 0; i < n; ++i) {
        const hal::ImuSample& s = samples[i];
        if (first < 0) first = s.stamp;
        last = s.stamp;
        accel_norm +=
            std::sqrt(s.accel[0] * s.accel[0] + s.accel[1] * s.accel[1] + s.accel[2] * s.accel[2]);
        ++n_total;
      }
    }
    usleep(1000);
  }
  const hal::mavlink::MavlinkImuCounters& c = imu.counters();
  const hal::mavlink::ParserCounters& p = imu.parser_counters();
  const double span = last > first ? core::to_seconds(last - first) : 0.0;
  std::fprintf(
      out,
      "mavlink system=%u imu_message=%u heartbeats=%llu interval_acks=%llu interval_refused=%llu\n",
      static_cast<unsigned>(imu.system_id()), imu.imu_message(),
      static_cast<unsigned long long>(c.heartbeats),
      static_cast<unsigned long long>(c.interval_acks),
      static_cast<unsigned long long>(c.interval_refused));
  std::fprintf(
      out,
      "mavlink samples=%llu rate_hz=%.1f mean_accel_norm=%.3f frames=%llu crc_errors=%llu "
      "unknown_messages=%llu sequence_gaps=%llu signed_refused=%llu bytes_discarded=%llu "
      "samples_dropped=%llu reconnects=%llu silences=%llu link_errors=%llu\n",
      static_cast<unsigned long long>(n_total),
      span > 0 ? static_cast<double>(n_total - 1) / span : 0.0,
      n_total > 0 ? accel_norm / static_cast<double>(n_total) : 0.0,
      static_cast<unsigned long long>(p.frames), static_cast<unsigned long long>(p.crc_errors),
      static_cast<unsigned long long>(p.unknown_messages),
      static_cast<unsigned long long>(p.sequence_gaps),
      static_cast<unsigned long long>(p.signed_refused),
      static_cast<unsigned long long>(p.bytes_discarded),
      static_cast<unsigned long long>(c.samples_dropped),
      static_cast<unsigned long long>(c.reconnects), static_cast<unsigned long long>(c.silences),
      static_cast<unsigned long long>(c.link_errors));
  if (n_total == 0) {
    const std::string detail = error_of(*link);
    std::fprintf(err, "strider sensor-check: no IMU samples (%s)%s%s\n",
                 c.heartbeats == 0 ? "no autopilot heartbeat" : "heartbeats but no IMU stream",
                 detail.empty() ? "" : ": ", detail.c_str());
    return 1;
  }
  return 0;
}

int check_lidar(const Options& o, std::FILE* out, std::FILE* err, const CliSignals& signals) {
  if (o.model != "c16" && o.model != "vlp16")
    return usage(err, "sensor-check", "--model must be vlp16 or c16");
  hal::linux_backend::LinuxClock clock;
  core::Arena arena("sensor-check");
  hal::linux_backend::UdpLidarConfig cfg;
  cfg.decoder.model = o.model == "c16" ? hal::lidar::Model::kC16 : hal::lidar::Model::kVlp16;
  cfg.data_port = static_cast<std::uint16_t>(o.port);
  cfg.device_port = static_cast<std::uint16_t>(o.device_port);
  cfg.sensor_address = o.source;
  hal::linux_backend::UdpSpinningLidar lidar(cfg, clock);
  if (!lidar.init(arena).is_ok()) {
    std::fprintf(err, "strider sensor-check: %s\n", lidar.error().c_str());
    return 1;
  }
  std::vector<hal::LidarPoint> points(cfg.max_points_per_batch);
  std::uint64_t n_points = 0;
  const core::TimeNs start = clock.now();
  const core::TimeNs end = start + core::from_seconds(o.seconds);
  while (clock.now() < end && !stopped(signals)) {
    hal::LidarBatch b;
    b.points = points;
    if (lidar.read(b).is_ok()) {
      n_points += b.count;
      continue;
    }
    usleep(1000);
  }
  const hal::linux_backend::UdpLidarCounters& c = lidar.counters();
  const double secs = core::to_seconds(clock.now() - start);
  std::uint64_t malformed = 0;
  std::fprintf(out,
               "lidar packets=%llu packets_per_s=%.1f sweeps=%llu sweeps_per_s=%.2f points=%llu "
               "receive_buffer=%d\n",
               static_cast<unsigned long long>(c.packets), static_cast<double>(c.packets) / secs,
               static_cast<unsigned long long>(c.sweeps), static_cast<double>(c.sweeps) / secs,
               static_cast<unsigned long long>(n_points), lidar.granted_receive_buffer());
  std::fprintf(out, "lidar");
  static constexpr const char* kKinds[] = {
      "", "length", "block_flag", "azimuth", "return_mode", "model", "device_packet"};
  static_assert(std::size(kKinds) == static_cast<std::size_t>(hal::lidar::PacketError::kCount));
  for (int k = 1; k < static_cast<int>(hal::lidar::PacketError::kCount); ++k) {
    malformed += c.malformed[k];
    std::fprintf(out, " rejected_%s=%llu", kKinds[k],
                 static_cast<unsigned long long>(c.malformed[k]));
  }
  std::fprintf(
      out,
      " foreign=%llu truncated=%llu kernel_drops=%llu late_points=%llu device_packets=%llu "
      "device_errors=%llu no_sensor_time=%llu\n",
      static_cast<unsigned long long>(c.foreign), static_cast<unsigned long long>(c.truncated),
      static_cast<unsigned long long>(c.kernel_drops),
      static_cast<unsigned long long>(c.late_points),
      static_cast<unsigned long long>(c.device_packets),
      static_cast<unsigned long long>(c.device_errors),
      static_cast<unsigned long long>(c.no_sensor_time));
  if (c.packets == 0) {
    std::fprintf(err,
                 "strider sensor-check: no lidar packets on port %u (%llu datagrams: %llu foreign, "
                 "%llu malformed); "
                 "check the sensor's address and destination port\n",
                 static_cast<unsigned>(o.port), static_cast<unsigned long long>(c.datagrams),
                 static_cast<unsigned long long>(c.foreign),
                 static_cast<unsigned long long>(malformed));
    return 1;
  }
  return 0;
}

int check_camera(const Options& o, std::FILE* out, std::FILE* err, const CliSignals& signals) {
  if (o.device.empty()) return usage(err, "sensor-check", "camera needs --device /dev/videoN");
  if (o.format.size() != 4 && o.format.size() != 3)
    return usage(err, "sensor-check", "--format needs a fourcc (YUYV)");
  const std::string f = o.format + std::string(4 - o.format.size(), ' ');
  hal::linux_backend::LinuxClock clock;
  hal::linux_backend::V4l2Config cfg;
  cfg.device = o.device;
  cfg.width = static_cast<std::uint32_t>(o.width);
  cfg.height = static_cast<std::uint32_t>(o.height);
  cfg.formats[0] = hal::linux_backend::fourcc(f[0], f[1], f[2], f[3]);
  cfg.formats[1] = 0;
  hal::linux_backend::V4l2Capture cam(cfg, clock);
  if (!cam.open().is_ok()) {
    std::fprintf(err, "strider sensor-check: %s\n", cam.error().c_str());
    return 1;
  }
  // MJPG frames are decoded as the RGB-D camera does, to count what does not decode.
  core::Arena arena("sensor-check");
  hal::jpeg::JpegDecoder jpeg;
  std::vector<std::uint8_t> bgr;
  if (cam.format() == hal::linux_backend::kFourccMjpg) {
    if (!jpeg.init(arena, cam.width(), cam.height())) {
      std::fprintf(err, "strider sensor-check: no JPEG decoder for %ux%u\n", cam.width(),
                   cam.height());
      return 1;
    }
    bgr.resize(static_cast<std::size_t>(cam.width()) * cam.height() * 3);
  }
  std::uint64_t jpeg_ok = 0, jpeg_failed = 0;
  double decode_s = 0;
  std::string jpeg_last;
  const core::TimeNs start = clock.now();
  const core::TimeNs end = start + core::from_seconds(o.seconds);
  core::TimeNs first = -1, last = -1;
  std::uint64_t frames = 0, after_disconnect = 0, backwards = 0;
  int step = 0;  // the vivid fault script's progress
  while (clock.now() < end && !stopped(signals)) {
    if (o.vivid_faults) {
      // 1 s: three error frames; 2 s: half the buffers dropped; 3 s: none; 4 s: unplugged.
      const double t = core::to_seconds(clock.now() - start);
      if (step < 3 && t > 1.0 + 0.1 * step) {
        if (!cam.set_control("Inject V4L2_BUF_FLAG_ERROR", 1))
          std::fprintf(err, "no error-injection control\n");
        ++step;
      } else if (step == 3 && t > 2.0) {
        (void)cam.set_control("Percentage of Dropped Buffers", 50);
        ++step;
      } else if (step == 4 && t > 3.0) {
        (void)cam.set_control("Percentage of Dropped Buffers", 0);
        ++step;
      } else if (step == 5 && t > 4.0) {
        (void)cam.set_control("Disconnect", 1);
        ++step;
      }
    }
    hal::linux_backend::V4l2Frame fr;
    const core::Status st = cam.next(fr, 50);
    if (st.is_ok()) {
      const core::TimeNs handed = clock.now();
      if (!bgr.empty()) {
        const hal::jpeg::JpegError e =
            jpeg.decode(fr.data, fr.bytes, bgr.data(), cam.width(), cam.height(),
                        static_cast<std::size_t>(cam.width()) * 3);
        decode_s += core::to_seconds(clock.now() - handed);
        if (e == hal::jpeg::JpegError::kNone) {
          ++jpeg_ok;
        } else {
          ++jpeg_failed;
          jpeg_last = std::string(hal::jpeg::to_string(e)) + ": " + jpeg.detail();
        }
      }
      if (last >= 0 && fr.stamp <= last) ++backwards;
      if (first < 0) first = fr.stamp;
      last = fr.stamp;
      ++frames;
      if (cam.counters().disconnects > 0) ++after_disconnect;
      cam.release(fr);
    } else if (st.code() == core::StatusCode::kNotConnected) {
      usleep(20000);
    }
  }
  const hal::linux_backend::V4l2Counters& c = cam.counters();
  char fc[5];
  hal::linux_backend::fourcc_text(cam.format(), fc);
  const double span = last > first ? core::to_seconds(last - first) : 0.0;
  std::fprintf(out, "camera driver=%s card=\"%s\" format=%s width=%u height=%u buffers=%u\n",
               cam.driver().c_str(), cam.card().c_str(), fc, cam.width(), cam.height(),
               cam.buffer_count());
  std::fprintf(
      out,
      "camera frames=%llu fps=%.2f error_frames=%llu bad_size=%llu sequence_gaps=%llu eagain=%llu "
      "eio=%llu disconnects=%llu opens=%llu open_failures=%llu clock_not_monotonic=%llu "
      "stamps_backwards=%llu frames_after_disconnect=%llu\n",
      static_cast<unsigned long long>(frames),
      span > 0 ? static_cast<double>(frames - 1) / span : 0.0,
      static_cast<unsigned long long>(c.error_frames), static_cast<unsigned long long>(c.bad_size),
      static_cast<unsigned long long>(c.sequence_gaps), static_cast<unsigned long long>(c.eagain),
      static_cast<unsigned long long>(c.eio), static_cast<unsigned long long>(c.disconnects),
      static_cast<unsigned long long>(c.opens), static_cast<unsigned long long>(c.open_failures),
      static_cast<unsigned long long>(c.clock_not_monotonic),
      static_cast<unsigned long long>(backwards),
      static_cast<unsigned long long>(after_disconnect));
  if (!bgr.empty()) {
    std::fprintf(
        out, "camera jpeg_decoded=%llu jpeg_errors=%llu decode_ms_mean=%.2f%s%s\n",
        static_cast<unsigned long long>(jpeg_ok), static_cast<unsigned long long>(jpeg_failed),
        jpeg_ok + jpeg_failed > 0 ? decode_s * 1e3 / static_cast<double>(jpeg_ok + jpeg_failed)
                                  : 0.0,
        jpeg_last.empty() ? "" : " last_error=", jpeg_last.c_str());
  }
  if (frames == 0) {
    std::fprintf(err, "strider sensor-check: no frames: %s\n", cam.error().c_str());
    return 1;
  }
  return 0;
}

int check_rgbd(const Options& o, std::FILE* out, std::FILE* err, const CliSignals& signals) {
  if (o.device.empty()) return usage(err, "sensor-check", "rgbd needs --device COLOUR_NODE");
  if (o.depth_format != "Z16" && o.depth_format != "Y16")
    return usage(err, "sensor-check", "--depth-format needs Z16 or Y16");
  hal::linux_backend::LinuxClock clock;
  if (o.format != "YUYV" && o.format != "MJPG")
    return usage(err, "sensor-check", "rgbd --format needs YUYV or MJPG");
  RgbdConfig rc;
  rc.device = o.device;
  rc.depth_device = o.depth;
  rc.color_format = o.format;
  rc.depth_format = o.depth_format;
  rc.width = static_cast<std::uint32_t>(o.width);
  rc.height = static_cast<std::uint32_t>(o.height);
  rc.pair_ms = o.pair_ms;
  const hal::linux_backend::V4l2RgbdConfig cfg = v4l2_rgbd_config(rc);
  hal::linux_backend::V4l2RgbdCamera cam(cfg, clock);
  core::Arena arena("sensor-check");
  if (const core::Status s = cam.init(arena); !s.is_ok()) {
    std::fprintf(err, "strider sensor-check: %s%s%s\n", s.message(), cam.color().error().c_str(),
                 cam.depth().error().c_str());
    return 1;
  }
  const std::size_t px = static_cast<std::size_t>(cfg.intrinsics.width) * cfg.intrinsics.height;
  std::vector<std::uint8_t> color(px * 3);
  std::vector<std::uint16_t> depth(px);
  std::uint64_t frames = 0, nonzero = 0;
  double abs_dt = 0;
  std::vector<double> handoff_us;
  handoff_us.reserve(100000);
  const core::TimeNs end = clock.now() + core::from_seconds(o.seconds);
  while (clock.now() < end && !stopped(signals)) {
    hal::RgbdFrame f;
    f.color = color;
    f.depth = depth;
    if (cam.read_frame(f).is_ok()) {
      ++frames;
      abs_dt += std::fabs(core::to_seconds(f.color_stamp - f.depth_stamp));
      if (handoff_us.size() < handoff_us.capacity())
        handoff_us.push_back(static_cast<double>(cam.last_handoff()) * 1e-3);
      for (std::size_t i = 0; i < px; i += 97) nonzero += depth[i] != 0 ? 1 : 0;
    } else {
      usleep(2000);
    }
  }
  const hal::linux_backend::V4l2RgbdCounters& c = cam.counters();
  const std::size_t samples = (px + 96) / 97;  // depth pixels looked at per frame
  std::fprintf(
      out,
      "rgbd pairs=%llu unpaired_color=%llu unpaired_depth=%llu color_frames=%llu depth_frames=%llu "
      "mean_abs_dt_ms=%.3f depth_nonzero_share=%.3f color_error_frames=%llu "
      "depth_error_frames=%llu jpeg_errors=%llu\n",
      static_cast<unsigned long long>(c.pairs), static_cast<unsigned long long>(c.unpaired_color),
      static_cast<unsigned long long>(c.unpaired_depth),
      static_cast<unsigned long long>(cam.color().counters().frames),
      static_cast<unsigned long long>(cam.depth().counters().frames),
      frames > 0 ? abs_dt / static_cast<double>(frames) * 1e3 : 0.0,
      frames > 0 ? static_cast<double>(nonzero) / static_cast<double>(frames * samples) : 0.0,
      static_cast<unsigned long long>(cam.color().counters().error_frames),
      static_cast<unsigned long long>(cam.depth().counters().error_frames),
      static_cast<unsigned long long>(c.jpeg_errors));
  if (!handoff_us.empty()) {
    std::sort(handoff_us.begin(), handoff_us.end());
    const auto at = [&](double q) {
      return handoff_us[static_cast<std::size_t>(q * static_cast<double>(handoff_us.size() - 1))];
    };
    std::fprintf(out, "rgbd handoff_us_p50=%.0f handoff_us_p99=%.0f handoff_us_max=%.0f\n", at(0.5),
                 at(0.99), handoff_us.back());
  }
  if (frames == 0) {
    std::fprintf(err, "strider sensor-check: no paired frames\n");
    return 1;
  }
  return 0;
}

int check_usb(const Options& o, std::FILE* out, std::FILE* err, const CliSignals& signals) {
  namespace lb = hal::linux_backend;
  lb::UsbMatch m;
  if (o.usb.empty() || !lb::parse_usb_match(o.usb, m))
    return usage(err, "sensor-check", "usb needs --usb VID[:PID[:SERIAL]] in hex (15d1:0000)");
  // Watch first, so a reset's own removal and arrival are seen.
  lb::UsbHotplug hotplug(m);
  if (o.watch > 0 && !hotplug.open().is_ok()) {
    std::fprintf(err, "strider sensor-check: %s\n", hotplug.error().c_str());
    return 1;
  }
  std::vector<lb::UsbDeviceInfo> found;
  std::string error;
  if (!lb::find_usb_devices(m, found, error)) {
    std::fprintf(err, "strider sensor-check: %s\n", error.c_str());
    return 1;
  }
  for (const lb::UsbDeviceInfo& d : found) {
    std::string nodes;
    for (const std::string& n : d.nodes) nodes += (nodes.empty() ? "" : ",") + n;
    std::fprintf(out,
                 "usb device=%04x:%04x bus=%u address=%u port=%s serial=\"%s\" manufacturer=\"%s\" "
                 "product=\"%s\" nodes=%s\n",
                 d.vendor, d.product, d.bus, d.address, d.port_path.c_str(), d.serial.c_str(),
                 d.manufacturer.c_str(), d.product_name.c_str(),
                 nodes.empty() ? "-" : nodes.c_str());
  }
  std::fprintf(out, "usb matched=%zu\n", found.size());
  if (o.usb_reset && !found.empty()) {
    const bool ok = lb::reset_usb_device(m, error);
    std::fprintf(out, "usb reset=%s%s%s\n", ok ? "ok" : "failed",
                 ok ? "" : " error=", ok ? "" : error.c_str());
    if (!ok) return 1;
  }
  if (o.watch > 0) {
    hal::linux_backend::LinuxClock clock;
    const core::TimeNs end = clock.now() + core::from_seconds(o.watch);
    while (clock.now() < end && !stopped(signals)) {
      (void)hotplug.poll();
      usleep(20000);
    }
    (void)hotplug.poll();
    std::fprintf(out, "usb arrivals=%llu removals=%llu malformed=%llu\n",
                 static_cast<unsigned long long>(hotplug.arrivals()),
                 static_cast<unsigned long long>(hotplug.removals()),
                 static_cast<unsigned long long>(hotplug.malformed()));
    return 0;
  }
  return found.empty() ? 1 : 0;
}

// A robot file's sensor, at the link its keys name: the same checks, configured once.
int check_robot_sensor(Options o, std::FILE* out, std::FILE* err, const CliSignals& signals) {
  if (o.robot.empty() || o.sensor.empty())
    return usage(err, "sensor-check", "robot needs --robot FILE and --sensor NAME");
  RobotConfig rc;
  try {
    rc = load_robot(o.robot);
  } catch (const ConfigError& e) {
    std::fprintf(err, "strider sensor-check: %s\n", e.what());
    return 2;
  }
  auto not_linux = [&](const std::string& backend) {
    std::fprintf(err, "strider sensor-check: %s: sensors.%s.backend is %s, not linux\n",
                 o.robot.c_str(), o.sensor.c_str(), backend.c_str());
    return 2;
  };
  const std::optional<ScannerConfig>* scanner = nullptr;
  if (o.sensor == "coronal_lidar") scanner = &rc.coronal_lidar;
  if (o.sensor == "horizontal_lidar") scanner = &rc.horizontal_lidar;
  if (scanner != nullptr) {
    if (!*scanner) return usage(err, "sensor-check", "the robot file has no " + o.sensor);
    const ScannerConfig& c = **scanner;
    if (c.backend != "linux") return not_linux(c.backend);
    o.device = c.device;
    o.tcp = c.tcp;
    o.usb = c.usb;
    o.usb_reset = c.usb_reset;
    o.baud = c.baud;
    o.steps = c.steps;
    return check_scip(o, out, err, signals);
  }
  if (o.sensor == "spinning_lidar") {
    if (!rc.spinning_lidar)
      return usage(err, "sensor-check", "the robot file has no spinning_lidar");
    const SpinningLidarConfig& c = *rc.spinning_lidar;
    if (c.backend != "linux") return not_linux(c.backend);
    o.model = c.model;
    o.port = c.data_port;
    o.device_port = c.device_port;
    o.source = c.source;
    return check_lidar(o, out, err, signals);
  }
  if (o.sensor == "imu") {
    if (rc.imu.backend != "linux") return not_linux(rc.imu.backend);
    o.device = rc.imu.device;
    o.udp = rc.imu.udp_port;
    o.baud = rc.imu.baud;
    return check_mavlink(o, out, err, signals);
  }
  if (o.sensor == "rgbd") {
    if (!rc.rgbd) return usage(err, "sensor-check", "the robot file has no rgbd");
    const RgbdConfig& c = *rc.rgbd;
    if (c.backend != "linux") return not_linux(c.backend);
    o.device = c.device;
    o.depth = c.depth_device;
    o.format = c.color_format;
    o.depth_format = c.depth_format;
    o.pair_ms = c.pair_ms;
    o.width = c.width;
    o.height = c.height;
    return check_rgbd(o, out, err, signals);
  }
  return usage(err, "sensor-check",
               "--sensor needs coronal_lidar, horizontal_lidar, spinning_lidar, imu or rgbd");
}

// ---------------------------------------------------------------------------- simulated sensors

// A 4 x 6 m room around the sensor (1.5 m to the left wall, 1 m to the back).
class Room final : public hal::sim::ScanSource {
 public:
  void scan(std::uint64_t index, std::span<std::uint32_t> mm,
            std::span<std::uint32_t> in) override {
    for (std::size_t i = 0; i < mm.size(); ++i) {
      const double a = (static_cast<double>(i) - 540.0) * 2.0 * M_PI / 1440.0;
      const double c = std::cos(a), s = std::sin(a);
      double r = 1e9;
      if (c > 1e-9) r = std::min(r, 5.0 / c);
      if (c < -1e-9) r = std::min(r, -1.0 / c);
      if (s > 1e-9) r = std::min(r, 1.5 / s);
      if (s < -1e-9) r = std::min(r, -2.5 / s);
      mm[i] = static_cast<std::uint32_t>(std::lround(r * 1000.0)) +
              static_cast<std::uint32_t>(index % 3);
      in[i] = 1000;
    }
  }
};

// An IMU at rest: gravity and nothing else, at 200 Hz on the host clock.
class RestingImu final : public hal::Imu {
 public:
  explicit RestingImu(const hal::Clock& clock) : clock_(clock), next_(clock.now()) {}
  core::Status read(std::span<hal::ImuSample> out, std::size_t& count) override {
    count = 0;
    const core::TimeNs now = clock_.now();
    while (next_ <= now && count < out.size()) {
      hal::ImuSample& s = out[count++];
      s = hal::ImuSample{};
      s.stamp = next_;
      s.accel[2] = 9.80665F;
      next_ += core::from_ms(5);
    }
    if (next_ <= now) next_ = now;  // a stalled reader loses samples, it does not get a burst
    return count > 0 ? core::Status::ok() : core::Status::no_data();
  }

 private:
  const hal::Clock& clock_;
  core::TimeNs next_;
};

// The device end of a link: a new pty (path printed; the pair keeps a handle on the slave so it
// never hangs up between two openings of the driver) or a given tty, in raw mode. The returned
// descriptor is the caller's to close.
int open_device_end(const Options& o, const char* kind, std::FILE* out, std::FILE* err,
                    hal::linux_backend::PtyPair& pty) {
  int fd = -1;
  std::string path;
  if (o.tty.empty()) {
    std::string why;
    if (!pty.open(why)) {
      std::fprintf(err, "strider sim-sensor: %s\n", why.c_str());
      return -1;
    }
    path = pty.slave;
    fd = pty.master;
    pty.master = -1;  // handed over
  } else {
    path = o.tty;
    fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    termios t{};
    if (fd < 0) {
      char buf[128];
      std::fprintf(err, "strider sim-sensor: %s: %s\n", path.c_str(),
                   core::errno_text(errno, buf, sizeof buf));
      return -1;
    }
    if (::tcgetattr(fd, &t) == 0) {
      ::cfmakeraw(&t);
      (void)::tcsetattr(fd, TCSANOW, &t);
    }
  }
  std::fprintf(out, "sim-sensor %s pty=%s\n", kind, path.c_str());
  std::fflush(out);
  return fd;
}

// Raw mode on a tty handle.
void make_raw(int fd) {
  termios t{};
  if (::tcgetattr(fd, &t) == 0) {
    ::cfmakeraw(&t);
    (void)::tcsetattr(fd, TCSANOW, &t);
  }
}

// Serves the device on the link until the time is up. A given tty that hangs up (a USB
// gadget's port when the cable is pulled) is reopened: the sensor itself keeps running.
template <class Device>
int serve(int fd, const std::string& tty, Device& dev, double seconds, const CliSignals& signals,
          const hal::Clock& clock) {
  const core::TimeNs end = clock.now() + core::from_seconds(seconds);
  std::uint8_t buf[8192];
  while (clock.now() < end && !stopped(signals)) {
    if (fd < 0) {
      fd = ::open(tty.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
      if (fd < 0) {
        usleep(100000);
        continue;
      }
      make_raw(fd);
    }
    bool hung_up = false;
    for (;;) {
      const ssize_t n = ::read(fd, buf, sizeof buf);
      if (n > 0) {
        dev.receive({buf, static_cast<std::size_t>(n)});
        continue;
      }
      if (n < 0 && errno == EIO) hung_up = true;
      if (n == 0) {
        pollfd p{fd, POLLIN, 0};
        hung_up = ::poll(&p, 1, 0) == 1 && (p.revents & (POLLHUP | POLLERR)) != 0;
      }
      break;
    }
    if (hung_up && !tty.empty()) {
      ::close(fd);
      fd = -1;
      continue;
    }
    const std::size_t n = dev.transmit(buf);
    std::size_t done = 0;
    while (done < n) {
      const ssize_t w = ::write(fd, buf + done, n - done);
      if (w <= 0) break;  // the host is not reading: the rest is lost, as on a UART
      done += static_cast<std::size_t>(w);
    }
    usleep(1000);
  }
  if (fd >= 0) ::close(fd);
  return 0;
}

int sim_lidar(const Options& o, std::FILE* out, std::FILE* err, const CliSignals& signals) {
  std::string host;
  std::uint16_t port = 0;
  if (!host_port(o.to, host, port)) return usage(err, "sim-sensor", "lidar needs --to HOST:PORT");
  if (o.model != "c16" && o.model != "vlp16")
    return usage(err, "sim-sensor", "--model must be vlp16 or c16");
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(port);
  if (::inet_pton(AF_INET, host.c_str(), &to.sin_addr) != 1)
    return usage(err, "sim-sensor", "--to needs an IPv4 address");
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return 1;
  hal::linux_backend::LinuxClock clock;
  const hal::lidar::EncoderConfig ec{
      o.model == "c16" ? hal::lidar::Model::kC16 : hal::lidar::Model::kVlp16, 3,
      hal::lidar::ReturnMode::kStrongest};
  // 600 rpm, 0.2 deg between firings: 24 firings (1.33 ms) per packet.
  const core::TimeNs firing = 55'555;
  const core::TimeNs start = clock.now();
  const core::TimeNs end = start + core::from_seconds(o.seconds);
  std::int64_t next = 0;
  std::uint64_t sent = 0;
  hal::lidar::Firing f[24];
  std::uint8_t buf[1212];
  std::fprintf(out, "sim-sensor lidar to=%s model=%s\n", o.to.c_str(), o.model.c_str());
  std::fflush(out);
  while (clock.now() < end && !stopped(signals)) {
    const std::int64_t due = (clock.now() - start) / (firing * 24);
    for (; next < due; ++next) {
      for (int i = 0; i < 24; ++i) {
        const std::int64_t k = next * 24 + i;
        f[i].azimuth = static_cast<std::uint16_t>((k * 20) % 36000);
        for (std::size_t l = 0; l < 16; ++l) {
          const double el =
              hal::lidar::nominal_elevation_deg(ec.model, 3, hal::lidar::kVlp16Product, l) * M_PI /
              180.0;
          f[i].distance[l] = static_cast<float>(5.0 / std::cos(el));  // a round room, 5 m
          f[i].intensity[l] = 80;
        }
      }
      const std::size_t n =
          hal::lidar::encode_packet(ec, f, static_cast<std::uint64_t>(clock.now()), buf);
      if (::sendto(fd, buf, n, 0, reinterpret_cast<sockaddr*>(&to), sizeof to) ==
          static_cast<ssize_t>(n))
        ++sent;
    }
    usleep(1000);
  }
  ::close(fd);
  std::fprintf(out, "sim-sensor lidar packets=%llu\n", static_cast<unsigned long long>(sent));
  return 0;
}

}  // namespace

int cmd_sensor_check(int argc, const char* const* argv, std::FILE* out, std::FILE* err,
                     const CliSignals& signals) {
  if (argc < 1) {
    std::fputs(kCheckUsage, err);
    return 2;
  }
  const std::string kind = argv[0];
  if (kind == "--help" || kind == "-h") {
    std::fputs(kCheckUsage, out);
    return 0;
  }
  Options o;
  bool help = false;
  if (const int rc = parse(argc, argv, "sensor-check", out, err, o, help); rc != 0 || help)
    return rc;
  if (kind == "scip") return check_scip(o, out, err, signals);
  if (kind == "mavlink") return check_mavlink(o, out, err, signals);
  if (kind == "lidar") return check_lidar(o, out, err, signals);
  if (kind == "camera") return check_camera(o, out, err, signals);
  if (kind == "rgbd") return check_rgbd(o, out, err, signals);
  if (kind == "usb") return check_usb(o, out, err, signals);
  if (kind == "robot") return check_robot_sensor(o, out, err, signals);
  return usage(
      err, "sensor-check",
      "unknown sensor kind '" + kind + "' (scip, mavlink, lidar, camera, rgbd, usb, robot)");
}

int cmd_sim_sensor(int argc, const char* const* argv, std::FILE* out, std::FILE* err,
                   const CliSignals& signals) {
  if (argc < 1) {
    std::fputs(kSimUsage, err);
    return 2;
  }
  const std::string kind = argv[0];
  if (kind == "--help" || kind == "-h") {
    std::fputs(kSimUsage, out);
    return 0;
  }
  Options o;
  bool help = false;
  if (const int rc = parse(argc, argv, "sim-sensor", out, err, o, help); rc != 0 || help) return rc;
  if (!o.seconds_given) o.seconds = 1e6;  // until a signal
  // A sensor is hardware that runs whatever the host's load: above its rate groups.
  if (o.rt_priority > 0 && !hal::linux_backend::set_fifo_self(static_cast<int>(o.rt_priority))) {
    std::fprintf(err, "strider sim-sensor: warning: SCHED_FIFO refused; normal scheduling\n");
  }
  hal::linux_backend::LinuxClock clock;
  hal::linux_backend::PtyPair pty;  // the device end's pty, when no --tty is given
  if (kind == "scip" && !o.ffs.empty()) {
    Room room;
    hal::sim::SimScipDevice dev({}, clock, &room);
    return serve_scip_ffs(o.ffs, dev, clock, o.seconds, signals, out, err);
  }
  if (kind == "scip") {
    const int fd = open_device_end(o, "scip", out, err, pty);
    if (fd < 0) return 1;
    Room room;
    hal::sim::SimScipDevice dev({}, clock, &room);
    return serve(fd, o.tty, dev, o.seconds, signals, clock);
  }
  if (kind == "mavlink") {
    const int fd = open_device_end(o, "mavlink", out, err, pty);
    if (fd < 0) return 1;
    RestingImu imu(clock);
    hal::sim::SimBody body;
    hal::sim::SimMavlinkDevice dev({}, clock, imu, body);
    return serve(fd, o.tty, dev, o.seconds, signals, clock);
  }
  if (kind == "lidar") return sim_lidar(o, out, err, signals);
  return usage(err, "sim-sensor", "unknown sensor kind '" + kind + "' (scip, mavlink, lidar)");
}

}  // namespace strider::app
