#include "sensor_cli.hpp"
#include "sensor_options.hpp"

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

using namespace sensor_cli;  // NOLINT(google-build-using-namespace): the tool's own helpers

namespace {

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
      // 1 s: three error frames; 2 s: 80 % of the buffers dropped (vivid drops at random:
      // at the 5 frames per second of an emulated guest half would leave a second without a
      // drop one run in 30); 3 s: none; 4 s: unplugged.
      const double t = core::to_seconds(clock.now() - start);
      if (step < 3 && t > 1.0 + 0.1 * step) {
        if (!cam.set_control("Inject V4L2_BUF_FLAG_ERROR", 1))
          std::fprintf(err, "no error-injection control\n");
        ++step;
      } else if (step == 3 && t > 2.0) {
        (void)cam.set_control("Percentage of Dropped Buffers", 80);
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

}  // namespace strider::app
