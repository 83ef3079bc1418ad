#include "linux_backend.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "drive_report.hpp"
#include "json_writer.hpp"
#include "sensor_info.hpp"
#include "strider/core/log.hpp"

namespace strider::app {

namespace {

hal::linux_backend::GpiodLineConfig line_config(const GpioLineConfig& g) {
  hal::linux_backend::GpiodLineConfig c;
  c.chip = g.chip.c_str();
  c.line_name = g.line_name.c_str();
  c.offset = g.line;
  c.active_low = g.active_low;
  return c;
}

// A tty named in the robot file must exist before its driver starts: a missing node is a
// cable, a udev rule or a typo, and is said so at once rather than retried silently.
bool node_exists(const std::string& path, const char* key, ErrorText& error) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) return true;
  char buf[64];
  error.set("%s: %s: %s (no such device node: unplugged, a missing udev rule, or a wrong path)",
            key, path.c_str(), core::errno_text(errno, buf, sizeof buf));
  return false;
}

bool split_host_port(const std::string& v, std::string& host, std::uint16_t& port) {
  const std::size_t colon = v.rfind(':');
  if (colon == std::string::npos || colon == 0) return false;
  const long p = std::strtol(v.c_str() + colon + 1, nullptr, 10);
  if (p <= 0 || p > 65535) return false;
  host = v.substr(0, colon);
  port = static_cast<std::uint16_t>(p);
  return true;
}

}  // namespace

// ---------------------------------------------------------------------------- drive devices

bool LinuxDriveDevices::open_lines(core::Arena& arena, const RobotConfig& rc, hal::Clock& clock,
                                   std::FILE* warn, ErrorText& error) {
  if (rc.estop.backend == "gpiod") {
    estop_gpiod_.emplace();
    hal::linux_backend::GpiodLineConfig lc = line_config(rc.estop);
    lc.rt_priority = 90;  // the e-stop's edge thread above every rate group
    const core::Status s =
        estop_gpiod_->open(arena, lc, core::from_seconds(rc.estop.debounce_s), 64);
    if (!s.is_ok()) {
      error.set("%s: gpio.estop: line %s:%u: %s", rc.file.c_str(), rc.estop.chip.c_str(),
                rc.estop.line, s.message());
      return false;
    }
    estop_ = &*estop_gpiod_;
  } else {
    std::fprintf(warn,
                 "strider: warning: %s: gpio.estop is simulated (backend sim): no button stops "
                 "this robot\n",
                 rc.file.c_str());
    estop_sim_.emplace(clock, false);
    if (!estop_sim_->init(arena, 64)) {
      error.set("e-stop edge ring");
      return false;
    }
    estop_ = &*estop_sim_;
  }
  if (rc.motor_enable.backend == "gpiod") {
    enable_gpiod_.emplace();
    const core::Status s = enable_gpiod_->open(line_config(rc.motor_enable), false);
    if (!s.is_ok()) {
      error.set("%s: gpio.motor_enable: line %s:%u: %s", rc.file.c_str(),
                rc.motor_enable.chip.c_str(), rc.motor_enable.line, s.message());
      return false;
    }
    enable_ = &*enable_gpiod_;
  }
  return true;
}

bool LinuxDriveDevices::open_can(core::Arena& arena, const RobotConfig& rc,
                                 const hal::WheelDrives& drives, ErrorText& error) {
  if (rc.can.backend != "socketcan") {
    error.set("%s: can.backend: expected socketcan on real devices, got '%s'", rc.file.c_str(),
              rc.can.backend.c_str());
    return false;
  }
  hal::CanFilter filters[16];
  const std::size_t nf = drives.receive_filters(filters);
  hal::linux_backend::SocketCanConfig cc;
  cc.interface_name = rc.can.interface_name.c_str();
  cc.filters = {filters, nf};
  cc.rx_capacity = rc.can.rx_queue;
  // I/O threads above the rate groups (fast 80, control 70), below the e-stop's edge thread.
  cc.rt_priority = 75;
  const core::Status s = can_.open(arena, cc);
  if (!s.is_ok()) {
    error.set("CAN interface %s: %s (%s: can.interface; check `ip link show %s`)",
              cc.interface_name, s.message(), rc.file.c_str(), cc.interface_name);
    return false;
  }
  return true;
}

int LinuxDriveDevices::read_back_enable() const {
  bool level = false;
  if (enable_gpiod_ && enable_gpiod_->read_back(level).is_ok()) return level ? 1 : 0;
  return -1;
}

// ---------------------------------------------------------------------------- sensors

hal::linux_backend::V4l2RgbdConfig v4l2_rgbd_config(const RgbdConfig& c) {
  hal::linux_backend::V4l2RgbdConfig cfg;
  cfg.color.device = c.device;
  cfg.depth.device = c.depth_device;
  cfg.color.width = cfg.depth.width = c.width;
  cfg.color.height = cfg.depth.height = c.height;
  cfg.intrinsics = c.intrinsics();
  cfg.color.formats[0] =
      c.color_format == "MJPG" ? hal::linux_backend::kFourccMjpg : hal::linux_backend::kFourccYuyv;
  cfg.color.formats[1] = 0;
  cfg.depth.formats[0] =
      c.depth_format == "Z16" ? hal::linux_backend::kFourccZ16 : hal::linux_backend::kFourccY16;
  cfg.depth.formats[1] = 0;
  cfg.pair_tolerance = static_cast<core::TimeNs>(c.pair_ms * 1e6);
  return cfg;
}

LinuxBackend::LinuxBackend(const MissionConfig& config, std::FILE* warn)
    : config_(config), warn_(warn) {}

LinuxBackend::~LinuxBackend() {
  close();
}

bool LinuxBackend::open_scanner(core::Arena& arena, const ScannerConfig& c, const char* name,
                                ErrorText& error) {
  const std::string key = config_.robot.file + ": sensors." + name;
  Scanner& s = scanners_[devices_.scanner_count];
  if (!c.usb.empty()) {
    hal::linux_backend::UsbBulkConfig uc;
    (void)hal::linux_backend::parse_usb_match(c.usb, uc.match);  // validated with the config
    uc.reset_on_open = c.usb_reset;
    s.link.stream = &s.link.usb.emplace(uc);
    s.link.where = "usb " + c.usb;
  } else if (!c.device.empty()) {
    if (!node_exists(c.device, (key + ".device").c_str(), error)) return false;
    s.link.stream = &s.link.serial.emplace(c.device, c.baud);
    s.link.where = c.device;
  } else {
    std::string host;
    std::uint16_t port = 0;
    if (!split_host_port(c.tcp, host, port)) {
      error.set("%s.tcp: expected HOST:PORT, got '%s'", key.c_str(), c.tcp.c_str());
      return false;
    }
    s.link.stream = &s.link.tcp.emplace(host, port);
    s.link.where = "tcp " + c.tcp;
  }
  hal::scip::ScipScannerConfig sc;
  sc.expected_steps = c.steps;
  s.driver.emplace(sc, *s.link.stream, clock_);
  if (!s.driver->init(arena, scanner_info(c))) {
    error.set("%s: scanner buffers", key.c_str());
    return false;
  }
  devices_.scanners[devices_.scanner_count++] = {&*s.driver, c.mount.pose(), name};
  return true;
}

bool LinuxBackend::open_lidar(core::Arena& arena, const SpinningLidarConfig& c, ErrorText& error) {
  hal::linux_backend::UdpLidarConfig uc;
  uc.decoder.model = c.model == "c16" ? hal::lidar::Model::kC16 : hal::lidar::Model::kVlp16;
  uc.decoder.rpm = static_cast<float>(c.rate_hz * 60.0);
  uc.decoder.range_min = static_cast<float>(c.range_min);
  uc.decoder.range_max = static_cast<float>(c.range_max);
  uc.data_port = c.data_port;
  uc.device_port = c.device_port;
  uc.sensor_address = c.source;
  uc.max_points_per_batch =
      c.channels * static_cast<std::uint32_t>(360.0 / c.azimuth_step_deg + 1.0);
  lidar_.emplace(uc, clock_);
  if (!lidar_->init(arena).is_ok()) {
    error.set("%s: sensors.spinning_lidar: UDP port %u: %s", config_.robot.file.c_str(),
              static_cast<unsigned>(c.data_port), lidar_->error().c_str());
    return false;
  }
  devices_.lidar = &*lidar_;
  devices_.lidar_mount = c.mount.pose();
  return true;
}

bool LinuxBackend::open_imu(core::Arena& arena, const ImuConfig& c, ErrorText& error) {
  const std::string key = config_.robot.file + ": sensors.imu";
  if (!c.device.empty()) {
    if (!node_exists(c.device, (key + ".device").c_str(), error)) return false;
    imu_link_.stream = &imu_link_.serial.emplace(c.device, c.baud);
    imu_link_.where = c.device;
  } else {
    imu_link_.stream = &imu_link_.udp.emplace(std::string(), c.udp_port);
    imu_link_.where = "udp " + std::to_string(c.udp_port);
  }
  hal::mavlink::MavlinkImuConfig mc;
  mc.queue = 1024;
  imu_.emplace(mc, *imu_link_.stream, clock_);
  if (!imu_->init(arena)) {
    error.set("%s: IMU buffers", key.c_str());
    return false;
  }
  devices_.imu = &*imu_;
  return true;
}

bool LinuxBackend::open_rgbd(core::Arena& arena, const RgbdConfig& c, ErrorText& error) {
  const std::string key = config_.robot.file + ": sensors.rgbd";
  if (!node_exists(c.device, (key + ".device").c_str(), error)) return false;
  if (!c.depth_device.empty() &&
      !node_exists(c.depth_device, (key + ".depth_device").c_str(), error))
    return false;
  const hal::linux_backend::V4l2RgbdConfig cfg = v4l2_rgbd_config(c);
  rgbd_.emplace(cfg, clock_);
  if (const core::Status s = rgbd_->init(arena); !s.is_ok()) {
    error.set("%s: %s %s%s%s", key.c_str(), c.device.c_str(), s.message(),
              rgbd_->color().error().c_str(), rgbd_->depth().error().c_str());
    return false;
  }
  devices_.rgbd = &*rgbd_;
  return true;
}

bool LinuxBackend::open(core::Arena& arena, ErrorText& error) {
  const RobotConfig& rc = config_.robot;
  arena_ = &arena;
  devices_.clock = &clock_;
  devices_.start = config_.start;
  devices_.min_x = config_.area[0];
  devices_.min_y = config_.area[1];
  devices_.max_x = config_.area[2];
  devices_.max_y = config_.area[3];
  // Every sensor must be a real one: a simulated sensor has no world to see here.
  auto real = [&](const std::string& backend, const char* name) {
    if (backend == "linux") return true;
    error.set(
        "%s: sensors.%s.backend: expected linux on a robot without a world, got '%s' (a "
        "simulated sensor needs the mission's world)",
        rc.file.c_str(), name, backend.c_str());
    return false;
  };
  const std::optional<ScannerConfig>* scanners[2] = {&rc.coronal_lidar, &rc.horizontal_lidar};
  const char* names[2] = {"coronal_lidar", "horizontal_lidar"};
  for (int k = 0; k < 2; ++k) {
    if (!*scanners[k]) continue;
    if (!real((*scanners[k])->backend, names[k]) ||
        !open_scanner(arena, **scanners[k], names[k], error))
      return false;
  }
  if (rc.spinning_lidar && (!real(rc.spinning_lidar->backend, "spinning_lidar") ||
                            !open_lidar(arena, *rc.spinning_lidar, error)))
    return false;
  if (rc.rgbd && (!real(rc.rgbd->backend, "rgbd") || !open_rgbd(arena, *rc.rgbd, error)))
    return false;
  if (!real(rc.imu.backend, "imu") || !open_imu(arena, rc.imu, error)) return false;
  if (!drive_.open_lines(arena, rc, clock_, warn_, error)) return false;
  devices_.estop = drive_.estop();
  devices_.motor_enable = drive_.motor_enable();
  devices_.can = &drive_.can();    // opened in connect(), once the master knows its filters
  devices_.pose_source = nullptr;  // the robot's own odometry + IMU yaw rate
  return true;
}

bool LinuxBackend::connect(const AssemblyTargets& targets, ErrorText& error) {
  // The arena is sealed only at the start barrier: the CAN receive ring still fits.
  return drive_.open_can(*arena_, config_.robot, *targets.drives, error);
}

void LinuxBackend::describe(const char* device, char* text, std::size_t size) const {
  if (size == 0) return;
  text[0] = '\0';
  const std::string_view d = device;
  for (std::size_t i = 0; i < devices_.scanner_count; ++i) {
    if (d != devices_.scanners[i].name) continue;
    const Scanner& s = scanners_[i];
    const auto* fd = dynamic_cast<const hal::linux_backend::FdStream*>(s.link.stream);
    std::snprintf(text, size, "%s: SCIP state %s, %s%s%s", s.link.where.c_str(),
                  hal::scip::to_string(s.driver->state()), s.driver->last_error(),
                  fd != nullptr && !fd->error().empty() ? ": " : "",
                  fd != nullptr ? fd->error().c_str() : "");
    return;
  }
  if (d == "spinning_lidar" && lidar_) {
    const hal::linux_backend::UdpLidarCounters& c = lidar_->counters();
    std::snprintf(
        text, size, "no packets on UDP port %u%s%s (%llu datagrams from other senders)%s%s",
        static_cast<unsigned>(config_.robot.spinning_lidar->data_port),
        config_.robot.spinning_lidar->source.empty() ? "" : " from ",
        config_.robot.spinning_lidar->source.c_str(), static_cast<unsigned long long>(c.foreign),
        lidar_->error().empty() ? "" : ": ", lidar_->error().c_str());
    return;
  }
  if (d == "imu" && imu_) {
    const auto* fd = dynamic_cast<const hal::linux_backend::FdStream*>(imu_link_.stream);
    std::snprintf(text, size, "%s: %s%s%s", imu_link_.where.c_str(),
                  imu_->counters().heartbeats == 0 ? "no autopilot heartbeat"
                                                   : "heartbeats but no IMU stream",
                  fd != nullptr && !fd->error().empty() ? ": " : "",
                  fd != nullptr ? fd->error().c_str() : "");
    return;
  }
  if (d == "rgbd" && rgbd_) {
    std::snprintf(text, size, "%s: no colour / depth pair%s%s", config_.robot.rgbd->device.c_str(),
                  rgbd_->color().error().empty() ? "" : ": ", rgbd_->color().error().c_str());
  }
}

void LinuxBackend::write_report(JsonWriter& j) const {
  write_socketcan_counters(j, drive_.can().detailed());
  for (std::size_t i = 0; i < devices_.scanner_count; ++i) {
    const hal::scip::ScipCounters& s = scanners_[i].driver->counters();
    j.begin_object((std::string("scip_") + devices_.scanners[i].name).c_str());
    j.field("state", hal::scip::to_string(scanners_[i].driver->state()));
    j.field("bad_checksum", s.bad_checksum);
    j.field("bad_length", s.bad_length);
    j.field("timeouts", s.timeouts);
    j.field("restarts", s.restarts);
    j.field("link_lost", s.link_lost);
    j.field("connects", s.connects);
    j.end_object();
  }
  if (imu_) {
    const hal::mavlink::MavlinkImuCounters& m = imu_->counters();
    const hal::mavlink::ParserCounters& p = imu_->parser_counters();
    j.begin_object("mavlink");
    j.field("heartbeats", m.heartbeats);
    j.field("frames", p.frames);
    j.field("crc_errors", p.crc_errors);
    j.field("samples_dropped", m.samples_dropped);
    j.field("reconnects", m.reconnects);
    j.field("silences", m.silences);
    j.end_object();
  }
  if (lidar_) {
    const hal::linux_backend::UdpLidarCounters& l = lidar_->counters();
    j.begin_object("udp_lidar");
    j.field("packets", l.packets);
    j.field("foreign", l.foreign);
    j.field("kernel_drops", l.kernel_drops);
    j.field("ring_full", l.ring_full);
    j.end_object();
  }
}

void LinuxBackend::close() {
  drive_.close();
}

}  // namespace strider::app
