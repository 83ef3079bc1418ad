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
