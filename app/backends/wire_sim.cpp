#include "wire_sim.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "json_writer.hpp"
#include "strider/core/log.hpp"

namespace strider::app {

namespace {}  // namespace

// ---------------------------------------------------------------------------- devices

void WireSim::ScanAdapter::scan(std::uint64_t /*index*/, std::span<std::uint32_t> mm,
                                std::span<std::uint32_t> in) {
  source->simulate(body->pose(), ranges.data(), intensities.data(), true);
  const std::size_t n = std::min(mm.size(), ranges.size());
  for (std::size_t i = 0; i < n; ++i) {
    const float r = ranges[i];
    mm[i] = std::isfinite(r) && r > 0 ? static_cast<std::uint32_t>(std::lround(r * 1000.0F)) : 0;
    in[i] = std::isfinite(intensities[i]) ? static_cast<std::uint32_t>(intensities[i]) : 0;
  }
}

hal::LaserScanner* WireSim::add_scanner(core::Arena& arena, const hal::Clock& clock,
                                        hal::sim::SimLaserScanner& source,
                                        const hal::sim::SimBody& body,
                                        const hal::LaserScannerInfo& info, const char* name,
                                        std::string& error) {
  if (scanner_count_ == kMaxScanners) {
    error = "wire simulation: at most two laser scanners";
    return nullptr;
  }
  Scanner& s = scanners_[scanner_count_];
  s.name = name;
  if (!s.pty.open(error)) {
    error = "wire simulation: " + error;
    return nullptr;
  }
  s.adapter.source = &source;
  s.adapter.body = &body;
  if (!s.adapter.ranges.init(arena, info.steps) || !s.adapter.ranges.resize(info.steps) ||
      !s.adapter.intensities.init(arena, info.steps) || !s.adapter.intensities.resize(info.steps)) {
    error = "wire simulation: scanner buffers";
    return nullptr;
  }
  // A UTM-30LX whose steps and rate are the robot file's (AMIN..AMAX = the steps).
  hal::sim::SimScipConfig dc;
  hal::scip::SensorModel& m = dc.model;
  std::snprintf(m.model, sizeof m.model, "UTM-30LX(Hokuyo Automatic Co.,Ltd.)");
  m.dmin = static_cast<std::uint32_t>(std::lround(info.range_min * 1000.0F));
  m.dmax = 60000;
  m.ares = static_cast<std::uint32_t>(std::lround(6.283185307179586 / info.angle_increment));
  m.afrt = static_cast<std::uint32_t>(std::lround(-info.angle_min / info.angle_increment));
  m.amin = 0;
  m.amax = info.steps - 1;
  m.scan_rpm =
      static_cast<std::uint32_t>(std::lround(60e9 / static_cast<double>(info.scan_period)));
  dc.seed = 17 + scanner_count_;
  s.device.emplace(dc, clock, &s.adapter);
  s.port.emplace(s.pty.slave, 115200);
  hal::scip::ScipScannerConfig sc;
  sc.expected_steps = info.steps;
  s.driver.emplace(sc, *s.port, clock);
  if (!s.driver->init(arena, info)) {
    error = "wire simulation: scanner driver buffers";
    return nullptr;
  }
  ++scanner_count_;
  return &*s.driver;
}

WireSim::Lidar::Lidar() = default;
WireSim::ImuWire::ImuWire() = default;

WireSim::Lidar::~Lidar() {
  if (tx >= 0) ::close(tx);
}

hal::SpinningLidar* WireSim::add_lidar(core::Arena& arena, const hal::Clock& clock,
                                       hal::sim::SimSpinningLidar& source, const std::string& model,
                                       std::span<const float> elevation_deg, float azimuth_step_deg,
                                       float range_min, float range_max, std::string& error) {
  Lidar& l = lidar_.emplace();
  hal::sim::SimLidarPacketizerConfig pc;
  pc.model = model == "vlp16" ? hal::lidar::Model::kVlp16 : hal::lidar::Model::kC16;
  pc.version = 3;
  l.packetizer.emplace(pc, source);
  const char* why = "";
  if (!l.packetizer->init(arena, elevation_deg, azimuth_step_deg, why)) {
    error = std::string("wire simulation: spinning lidar: ") + why;
    return nullptr;
  }
  // The "sensor" sends from its own loopback socket; the driver accepts only that source.
  l.tx = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  if (l.tx < 0 || ::bind(l.tx, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      ::getsockname(l.tx, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    error = "wire simulation: lidar sender socket: " + core::errno_string(errno);
    return nullptr;
  }
  l.from_port = ntohs(a.sin_port);
  hal::linux_backend::UdpLidarConfig uc;
  uc.decoder.model = pc.model;
  uc.decoder.rpm = source.info().rpm;
  uc.decoder.range_min = range_min;
  uc.decoder.range_max = range_max;
  uc.bind_address = "127.0.0.1";
  uc.data_port = 0;
  uc.sensor_address = "127.0.0.1";
  uc.sensor_port = l.from_port;
  uc.max_points_per_batch = source.info().max_points_per_batch;
  uc.ring_packets = 512;
  l.driver.emplace(uc, clock);
  const core::Status st = l.driver->init(arena);
  if (!st.is_ok()) {
    error = "wire simulation: lidar receiver: " + l.driver->error();
    return nullptr;
  }
  l.to_port = l.driver->data_port();
  return &*l.driver;
}

hal::Imu* WireSim::add_imu(core::Arena& arena, const hal::Clock& clock, hal::sim::SimImu& source,
                           const hal::sim::SimBody& body, std::string& error) {
  ImuWire& w = imu_.emplace();
  if (!w.pty.open(error)) {
    error = "wire simulation: " + error;
    return nullptr;
  }
  w.device.emplace(hal::sim::SimMavlinkConfig{}, clock, source, body);
  w.port.emplace(w.pty.slave, 921600);
  hal::mavlink::MavlinkImuConfig mc;
  mc.queue = 512;
  w.driver.emplace(mc, *w.port, clock);
  if (!w.driver->init(arena)) {
    error = "wire simulation: imu driver buffers";
    return nullptr;
  }
  return &*w.driver;
}

bool WireSim::capture_lidar(const std::string& path, double seconds, std::string& error) {
  if (!lidar_) return true;
  if (!lidar_->capture.open(path, error)) return false;
  lidar_->capture_until = core::from_seconds(seconds);
  return true;
}

void WireSim::step(core::TimeNs now) {
  std::uint8_t buf[4096];
  for (std::size_t i = 0; i < scanner_count_; ++i) {
    Scanner& s = scanners_[i];
    for (std::size_t n = s.pty.read(buf, sizeof buf); n > 0; n = s.pty.read(buf, sizeof buf)) {
      s.device->receive({buf, n});
    }
    const std::size_t out = s.device->transmit(buf);
    if (out > 0 && !s.pty.write(buf, out)) ++pty_overruns_;
  }
  if (imu_) {
    for (std::size_t n = imu_->pty.read(buf, sizeof buf); n > 0;
         n = imu_->pty.read(buf, sizeof buf)) {
      imu_->device->receive({buf, n});
    }
    const std::size_t out = imu_->device->transmit(buf);
    if (out > 0 && !imu_->pty.write(buf, out)) ++pty_overruns_;
  }
  if (lidar_) {
    Lidar& l = *lidar_;
    l.packetizer->step();
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    to.sin_port = htons(l.to_port);
    std::size_t size = 0;
    core::TimeNs first = 0;
    while (l.packetizer->pop(buf, size, first)) {
      if (::sendto(l.tx, buf, size, 0, reinterpret_cast<sockaddr*>(&to), sizeof to) !=
          static_cast<ssize_t>(size)) {
        ++l.send_errors;
      }
      if (l.capture_until >= 0) {
        if (l.capture_from < 0) l.capture_from = now;
        if (now - l.capture_from <= l.capture_until) {
          // Stamped with the simulated time: the capture replays at the simulated rate.
          std::uint32_t ip = 0x7F000001;
          hal::lidar::Datagram d{now,        ip, ip, l.from_port, hal::lidar::kDefaultDataPort,
                                 {buf, size}};
          (void)l.capture.write(d);
        } else {
          l.capture.close();
          l.capture_until = -1;
        }
      }
    }
  }
}

void WireSim::write_report(JsonWriter& j) const {
  j.begin_object("wire");
  j.field("pty_overruns", pty_overruns_);
  for (std::size_t i = 0; i < scanner_count_; ++i) {
    const Scanner& s = scanners_[i];
    const hal::scip::ScipCounters& c = s.driver->counters();
    j.begin_object(s.name.c_str());
    j.field("transport", std::string("scip over pty ") + s.pty.slave);
    j.field("state", hal::scip::to_string(s.driver->state()));
    j.field("scans", c.scans);
    j.field("scans_unread", c.scans_unread);
    j.field("connects", c.connects);
    j.field("bad_checksum", c.bad_checksum);
    j.field("bad_length", c.bad_length);
    j.field("bad_status", c.bad_status);
    j.field("stale_replies", c.stale_replies);
    j.field("timeouts", c.timeouts);
    j.field("silences", c.silences);
    j.field("restarts", c.restarts);
    j.field("link_lost", c.link_lost);
    j.field("time_offset_ns", static_cast<std::int64_t>(s.driver->time_offset()));
    j.field("device_scans_sent", s.device->scans_sent());
    j.end_object();
  }
  if (lidar_) {
    const hal::linux_backend::UdpLidarCounters& c = lidar_->driver->counters();
    j.begin_object("spinning_lidar");
    j.field("transport", "udp loopback, recvmmsg");
    j.field("packets_sent", lidar_->packetizer->packets());
    j.field("packets", c.packets);
    j.field("datagrams", c.datagrams);
    j.field("points", c.points);
    j.field("sweeps", c.sweeps);
    j.field("foreign", c.foreign);
    j.field("kernel_drops", c.kernel_drops);
    j.field("late_points", c.late_points);
    std::uint64_t malformed = 0;
    for (const std::uint64_t m : c.malformed) malformed += m;
    j.field("malformed", malformed);
    j.field("receive_buffer", static_cast<std::int64_t>(lidar_->driver->granted_receive_buffer()));
    j.end_object();
  }
  if (imu_) {
    const hal::mavlink::MavlinkImuCounters& c = imu_->driver->counters();
    const hal::mavlink::ParserCounters& pc = imu_->driver->parser_counters();
    j.begin_object("imu");
    j.field("transport", std::string("mavlink over pty ") + imu_->pty.slave);
    j.field("samples", c.samples);
    j.field("samples_dropped", c.samples_dropped);
    j.field("heartbeats", c.heartbeats);
    j.field("interval_requests", c.interval_requests);
    j.field("interval_acks", c.interval_acks);
    j.field("frames", pc.frames);
    j.field("crc_errors", pc.crc_errors);
    j.field("sequence_gaps", pc.sequence_gaps);
    j.field("reconnects", c.reconnects);
    j.end_object();
  }
  j.end_object();
}

}  // namespace strider::app
