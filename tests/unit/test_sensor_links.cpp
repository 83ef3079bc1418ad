// The sensor drivers on real kernel interfaces of the host: the UDP lidar on loopback sockets
// (recvmmsg, source filtering, SO_RXQ_OVFL drop counting, sweep cutting with lost and reordered
// packets) and the MAVLink IMU over UDP and over a pty pair with the tty transport.
#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <vector>

#include "strider/hal/lidar/packets.hpp"
#include "strider/hal/linux/byte_streams.hpp"
#include "strider/hal/linux/linux_clock.hpp"
#include "strider/hal/linux/udp_lidar.hpp"
#include "strider/hal/mavlink/mavlink_imu.hpp"

namespace strider::hal {
namespace {

class Sender {
 public:
  explicit Sender(std::uint16_t from_port = 0) {
    fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = htons(from_port);
    EXPECT_EQ(::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    socklen_t len = sizeof a;
    (void)getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
  }
  ~Sender() { ::close(fd_); }
  Sender(const Sender&) = delete;
  Sender& operator=(const Sender&) = delete;
  void send(std::uint16_t to_port, const std::uint8_t* data, std::size_t n) const {
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    to.sin_port = htons(to_port);
    EXPECT_EQ(::sendto(fd_, data, n, 0, reinterpret_cast<sockaddr*>(&to), sizeof to),
              static_cast<ssize_t>(n));
  }
  [[nodiscard]] std::uint16_t port() const { return port_; }
  [[nodiscard]] int fd() const { return fd_; }

 private:
  int fd_ = -1;
  std::uint16_t port_ = 0;
};

// Packet k of a 600 rpm VLP-16: 24 firings 0.2 deg apart, every channel at 5 m + 1 cm per channel.
std::vector<std::uint8_t> vlp16_packet(std::size_t k) {
  std::vector<lidar::Firing> f(24);
  for (std::size_t i = 0; i < f.size(); ++i) {
    f[i].azimuth = static_cast<std::uint16_t>(((k * 24 + i) * 20) % 36000);
    for (std::size_t l = 0; l < 16; ++l) {
      f[i].distance[l] = 5.0F + 0.01F * static_cast<float>(l);
      f[i].intensity[l] = 100;
    }
  }
  std::vector<std::uint8_t> out(lidar::kPacketSize);
  out.resize(lidar::encode_packet({}, f, (k * 1327) * 1000ULL, out));
  return out;
}

struct LidarRig {
  linux_backend::LinuxClock clock;
  core::Arena arena{"t"};
  Sender sensor;
  std::unique_ptr<linux_backend::UdpSpinningLidar> lidar;
  std::vector<LidarPoint> points = std::vector<LidarPoint>(16 * 2000);

  explicit LidarRig(int rcvbuf = 4 << 20) {
    linux_backend::UdpLidarConfig cfg;
    cfg.bind_address = "127.0.0.1";
    cfg.data_port = 0;  // an ephemeral port
    cfg.sensor_address = "127.0.0.1";
    cfg.sensor_port = sensor.port();
    cfg.receive_buffer = rcvbuf;
    lidar = std::make_unique<linux_backend::UdpSpinningLidar>(cfg, clock);
    const core::Status st = lidar->init(arena);
    EXPECT_TRUE(st.is_ok()) << lidar->error();
  }
  // Reads every batch now available: points, sweeps closed.
  void drain(std::size_t& n_points, int& sweeps) {
    for (int i = 0; i < 10000; ++i) {
      LidarBatch b;
      b.points = points;
      if (!lidar->read(b).is_ok()) return;
      n_points += b.count;
      if (b.sweep_complete) ++sweeps;
      for (std::uint32_t k = 0; k < b.count; ++k) {
        const LidarPoint& p = b.points[k];
        const float r = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
        EXPECT_NEAR(r, 5.0F + 0.01F * 0, 0.2F);
      }
    }
  }
};

TEST(UdpLidar, LoopbackPacketsBecomeSweeps) {
  LidarRig rig;
  Sender stranger;
  // 1.5 revolutions (75 packets each), a stranger's packet, a short one, a DIFOP packet.
  for (std::size_t k = 0; k < 112; ++k) {
    const std::vector<std::uint8_t> p = vlp16_packet(k);
    rig.sensor.send(rig.lidar->data_port(), p.data(), p.size());
    if (k == 10) stranger.send(rig.lidar->data_port(), p.data(), p.size());
    if (k == 20) rig.sensor.send(rig.lidar->data_port(), p.data(), 1000);
    if (k == 30) {
      std::vector<std::uint8_t> d(lidar::kPacketSize);
      std::vector<float> el(16, 0.0F);
      for (std::size_t i = 0; i < 16; ++i)
        el[i] = lidar::nominal_elevation_deg(lidar::Model::kC16, 3, 0, i);
      (void)lidar::encode_difop(3, 600, el, d);
      rig.sensor.send(rig.lidar->data_port(), d.data(), d.size());
    }
  }
  usleep(20000);
  std::size_t n = 0;
  int sweeps = 0;
  rig.drain(n, sweeps);
  const linux_backend::UdpLidarCounters& c = rig.lidar->counters();
  EXPECT_EQ(c.packets, 112U);
  EXPECT_EQ(n, 112U * 384U);
  EXPECT_EQ(sweeps, 1);
  EXPECT_EQ(c.sweeps, 1U);
  EXPECT_EQ(c.foreign, 1U);
  EXPECT_EQ(c.malformed[static_cast<int>(lidar::PacketError::kLength)], 1U);
  EXPECT_EQ(c.malformed[static_cast<int>(lidar::PacketError::kDevicePacket)], 1U);
  EXPECT_EQ(c.kernel_drops, 0U);
  EXPECT_GT(rig.lidar->granted_receive_buffer(), 200000);
}

TEST(UdpLidar, ReorderedAcrossTheWrapIsLateAndLossDoesNotMergeRevolutions) {
  LidarRig rig;
  // Packets 0..74 are one revolution. Send 70..74, then 76, then 75 (late: before the cut,
  // arriving after it), then 77..80; and drop 150 (a loss right at the next wrap).
  std::vector<std::size_t> order;
  for (std::size_t k = 60; k < 75; ++k) order.push_back(k);
  order.push_back(76);
  order.push_back(74);  // its points are before the wrap of packet 75: late
  for (std::size_t k = 77; k < 155; ++k) {
    if (k != 150) order.push_back(k);
  }
  for (const std::size_t k : order) {
    const std::vector<std::uint8_t> p = vlp16_packet(k);
    rig.sensor.send(rig.lidar->data_port(), p.data(), p.size());
  }
  usleep(20000);
  std::size_t n = 0;
  int sweeps = 0;
  rig.drain(n, sweeps);
  EXPECT_EQ(sweeps, 2);
  EXPECT_EQ(rig.lidar->counters().late_points, 384U);
  EXPECT_EQ(rig.lidar->counters().packets, order.size());
}

TEST(UdpLidar, KernelDropsAreCounted) {
  LidarRig rig(4096);  // a tiny socket buffer
  const std::vector<std::uint8_t> p = vlp16_packet(0);
  for (int k = 0; k < 400; ++k) rig.sensor.send(rig.lidar->data_port(), p.data(), p.size());
  usleep(10000);
  std::size_t n = 0;
  int sweeps = 0;
  rig.drain(n, sweeps);
  // The kernel reports its drop count on the next datagram it delivers.
  rig.sensor.send(rig.lidar->data_port(), p.data(), p.size());
  usleep(5000);
  rig.drain(n, sweeps);
  EXPECT_LT(rig.lidar->counters().datagrams, 401U);  // the tiny buffer did overflow
#if STRIDER_QEMU_USER
  // qemu-user passes no SO_RXQ_OVFL ancillary data through recvmmsg; the emulated machine of
  // the target test bed runs the real kernel's path.
  if (rig.lidar->counters().kernel_drops == 0)
    GTEST_SKIP() << "SO_RXQ_OVFL not delivered by qemu-user";
#endif
  EXPECT_GT(rig.lidar->counters().kernel_drops, 0U);
  EXPECT_EQ(rig.lidar->counters().kernel_drops + rig.lidar->counters().datagrams, 401U);
}

TEST(UdpLidar, BadAddressIsAClearError) {
  linux_backend::LinuxClock clock;
  core::Arena arena("t");
  linux_backend::UdpLidarConfig cfg;
  cfg.sensor_address = "192.168.1.300";
  linux_backend::UdpSpinningLidar l(cfg, clock);
  EXPECT_FALSE(l.init(arena).is_ok());
  EXPECT_NE(l.error().find("192.168.1.300"), std::string::npos);
}

// ---------------------------------------------------------------------------- MAVLink links

std::size_t frame(std::uint32_t id, const std::uint8_t* payload, std::size_t len, std::uint8_t seq,
                  std::uint8_t* out) {
  return mavlink::encode_v2({out, mavlink::kMaxFrame}, {seq, 1, 1}, id, {payload, len});
}

TEST(MavlinkLinks, UdpAnswersTheFlightControllerThatSpoke) {
  linux_backend::LinuxClock clock;
  linux_backend::UdpStream link("127.0.0.1", 0);
  core::Arena arena("t");
  mavlink::MavlinkImu imu({}, link, clock);
  ASSERT_TRUE(imu.init(arena));
  imu.poll();  // opens
  ASSERT_TRUE(link.is_open());
  Sender fc;
  std::uint8_t p[mavlink::kMaxPayload] = {};
  std::uint8_t out[mavlink::kMaxFrame];
  mavlink::Heartbeat hb;
  hb.type = 10;
  hb.autopilot = 3;
  fc.send(link.local_port(), out, frame(mavlink::kHeartbeat, p, mavlink::pack(hb, p), 0, out));
  mavlink::HighresImu m;
  m.time_usec = 5'000'000;
  m.acc[2] = -9.8F;
  fc.send(link.local_port(), out, frame(mavlink::kHighresImu, p, mavlink::pack(m, p), 1, out));
  usleep(5000);
  std::vector<ImuSample> s(8);
  std::size_t n = 0;
  ASSERT_TRUE(imu.read(s, n).is_ok());
  EXPECT_EQ(n, 1U);
  EXPECT_FLOAT_EQ(s[0].accel[2], -9.8F);
  // The interval requests went back to the flight controller's socket.
  usleep(5000);
  std::uint8_t buf[512];
  const ssize_t got = ::recv(fc.fd(), buf, sizeof buf, MSG_DONTWAIT);
  ASSERT_GT(got, 0);
  mavlink::Parser parser;
  mavlink::Frame f;
  bool command = false;
  for (ssize_t i = 0; i < got; ++i) {
    if (parser.push(buf[i], f) && f.message_id == mavlink::kCommandLong) command = true;
  }
  EXPECT_TRUE(command);
}

TEST(MavlinkLinks, SerialPtyAtTheConfiguredBaud) {
  const int master = posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (master < 0) GTEST_SKIP() << "no pseudo terminals here";
  ASSERT_EQ(grantpt(master), 0);
  ASSERT_EQ(unlockpt(master), 0);
  linux_backend::LinuxClock clock;
  linux_backend::SerialPort port(ptsname(master), 921600);
  core::Arena arena("t");
  mavlink::MavlinkImu imu({}, port, clock);
  ASSERT_TRUE(imu.init(arena));
  imu.poll();
  ASSERT_TRUE(port.is_open()) << port.error();
  std::uint8_t p[mavlink::kMaxPayload] = {};
  std::uint8_t out[mavlink::kMaxFrame];
  mavlink::Heartbeat hb;
  hb.type = 10;
  hb.autopilot = 3;
  std::size_t len = frame(mavlink::kHeartbeat, p, mavlink::pack(hb, p), 0, out);
  ASSERT_EQ(::write(master, out, len), static_cast<ssize_t>(len));
  std::size_t total = 0;
  std::vector<ImuSample> s(16);
  for (int i = 0; i < 10; ++i) {
    mavlink::ScaledImu m;
    m.time_boot_ms = 1000 + static_cast<std::uint32_t>(i) * 5;
    m.acc[0] = 100;
    len = frame(mavlink::kScaledImu, p, mavlink::pack(m, p), static_cast<std::uint8_t>(i + 1), out);
    ASSERT_EQ(::write(master, out, len), static_cast<ssize_t>(len));
  }
  // The line discipline hands the bytes over from a work queue: wait for them (at most 2 s).
  for (int i = 0; i < 2000 && total < 10; ++i) {
    usleep(1000);
    std::size_t n = 0;
    if (imu.read(s, n).is_ok()) total += n;
  }
  EXPECT_EQ(total, 10U);
  EXPECT_TRUE(imu.connected());
  ::close(master);  // the flight controller's USB port vanishes
  for (int i = 0; i < 100 && port.is_open(); ++i) {
    usleep(1000);
    imu.poll();
  }
  EXPECT_FALSE(port.is_open());
  EXPECT_EQ(imu.counters().link_errors, 1U);
}

}  // namespace
}  // namespace strider::hal
