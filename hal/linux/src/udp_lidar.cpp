#include "strider/hal/linux/udp_lidar.hpp"
#include "strider/core/log.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <new>

namespace strider::hal::linux_backend {
namespace {

// Thread-safe error text.
constexpr std::size_t kControl = CMSG_SPACE(sizeof(std::uint32_t)) + 16;

struct Mmsg {
  mmsghdr* headers;
  iovec* iov;
  sockaddr_in* from;
  std::uint8_t* control;  // kControl per message
};

int open_udp(const std::string& bind_address, std::uint16_t port, int rcvbuf, int& granted,
             std::uint16_t& bound, std::string& error) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    error = std::string("socket: ") + core::errno_string(errno);
    return -1;
  }
  // The default socket buffer (about 200 kB) holds a fraction of a second of packets; a loaded
  // host would drop them. SO_RCVBUFFORCE passes rmem_max where the process may (CAP_NET_ADMIN).
  if (setsockopt(fd, SOL_SOCKET, SO_RCVBUFFORCE, &rcvbuf, sizeof rcvbuf) != 0) {
    (void)setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
  }
  socklen_t len = sizeof granted;
  (void)getsockopt(fd, SOL_SOCKET, SO_RCVBUF, &granted, &len);
  const int one = 1;
  (void)setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof one);
  (void)setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(port);
  addr.sin_addr.s_addr = htonl(INADDR_ANY);
  if (!bind_address.empty() && inet_pton(AF_INET, bind_address.c_str(), &addr.sin_addr) != 1) {
    error = "bind address '" + bind_address + "' is not an IPv4 address";
    ::close(fd);
    return -1;
  }
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    error = "bind " + (bind_address.empty() ? std::string("0.0.0.0") : bind_address) + ":" +
            std::to_string(port) + ": " + core::errno_string(errno);
    ::close(fd);
    return -1;
  }
  len = sizeof addr;
  (void)getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  bound = ntohs(addr.sin_port);
  return fd;
}

}  // namespace

UdpSpinningLidar::UdpSpinningLidar(const UdpLidarConfig& cfg, const Clock& clock)
    : cfg_(cfg), clock_(clock), sweeps_(cfg.cut_azimuth) {
  info_.channels = static_cast<std::uint16_t>(lidar::kChannels);
  info_.max_points_per_batch = cfg.max_points_per_batch;
  info_.rpm = cfg.decoder.rpm;
  info_.range_min = cfg.decoder.range_min;
  info_.range_max = cfg.decoder.range_max;
}

UdpSpinningLidar::~UdpSpinningLidar() {
  if (fd_ >= 0) ::close(fd_);
  if (device_fd_ >= 0) ::close(device_fd_);
}

core::Status UdpSpinningLidar::init(core::Arena& arena) {
  if (cfg_.ring_packets == 0 || cfg_.batch == 0 ||
      cfg_.max_points_per_batch < lidar::kPointsPerPacket) {
    error_ = "ring, batch or max_points_per_batch too small";
    return {core::StatusCode::kInvalidArgument, "udp lidar configuration"};
  }
  if (!cfg_.sensor_address.empty()) {
    in_addr a{};
    if (inet_pton(AF_INET, cfg_.sensor_address.c_str(), &a) != 1) {
      error_ = "sensor address '" + cfg_.sensor_address + "' is not an IPv4 address";
      return {core::StatusCode::kInvalidArgument, "udp lidar sensor address"};
    }
    sensor_ip_ = a.s_addr;
  }
  slots_ = arena.allocate<std::uint8_t>(cfg_.ring_packets * kSlotBytes);
  auto* m = arena.allocate<Mmsg>(1);
  const std::size_t b = cfg_.batch;
  if (slots_ == nullptr || m == nullptr || !meta_.init(arena, cfg_.ring_packets) ||
      !meta_.resize(cfg_.ring_packets) || !points_.init(arena, lidar::kPointsPerPacket) ||
      !points_.resize(lidar::kPointsPerPacket) || !converter_.init(arena)) {
    error_ = "out of start-up memory";
    return {core::StatusCode::kCapacityExceeded, "udp lidar buffers"};
  }
  m->headers = arena.allocate<mmsghdr>(b);
  m->iov = arena.allocate<iovec>(b);
  m->from = arena.allocate<sockaddr_in>(b);
  m->control = arena.allocate<std::uint8_t>(b * kControl);
  if (m->headers == nullptr || m->iov == nullptr || m->from == nullptr || m->control == nullptr) {
    error_ = "out of start-up memory";
    return {core::StatusCode::kCapacityExceeded, "udp lidar buffers"};
  }
  mmsg_ = m;
  fd_ = open_udp(cfg_.bind_address, cfg_.data_port, cfg_.receive_buffer, granted_rcvbuf_,
                 bound_port_, error_);
  if (fd_ < 0) return {core::StatusCode::kUnavailable, "udp lidar data socket"};
  if (cfg_.device_port != 0) {
    int granted = 0;
    std::uint16_t port = 0;
    device_fd_ = open_udp(cfg_.bind_address, cfg_.device_port, 1 << 16, granted, port, error_);
    if (device_fd_ < 0) return {core::StatusCode::kUnavailable, "udp lidar device socket"};
  }
  last_packet_ = clock_.now();
  return core::Status::ok();
}

void UdpSpinningLidar::receive() {
  auto* m = static_cast<Mmsg*>(mmsg_);
  while (size_ < cfg_.ring_packets) {
    // Contiguous free slots from the tail, at most one batch.
    const std::size_t tail = (head_ + size_) % cfg_.ring_packets;
    std::size_t want = std::min(cfg_.batch, cfg_.ring_packets - size_);
    want = std::min(want, cfg_.ring_packets - tail);
    for (std::size_t i = 0; i < want; ++i) {
      m->iov[i].iov_base = slots_ + (tail + i) * kSlotBytes;
      m->iov[i].iov_len = kSlotBytes;
      msghdr& h = m->headers[i].msg_hdr;
      std::memset(&h, 0, sizeof h);
      h.msg_name = &m->from[i];
      h.msg_namelen = sizeof(sockaddr_in);
      h.msg_iov = &m->iov[i];
      h.msg_iovlen = 1;
      h.msg_control = m->control + i * kControl;
      h.msg_controllen = kControl;
      m->headers[i].msg_len = 0;
    }
    const int got = ::recvmmsg(fd_, m->headers, static_cast<unsigned>(want), MSG_DONTWAIT, nullptr);
    if (got < 0) {
      if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) ++counters_.socket_errors;
      return;
    }
    // The receive time after the call: a time taken before it could precede a datagram's
    // arrival (the thread preempted in between), and the sensor clock's minimum-offset filter
    // would keep that too-early offset for a long time.
    const core::TimeNs now = clock_.now();
    for (int i = 0; i < got; ++i) {
      const msghdr& h = m->headers[i].msg_hdr;
      Slot& s = meta_[(tail + static_cast<std::size_t>(i)) % cfg_.ring_packets];
      ++counters_.datagrams;
      s.rx = now;
      s.length = static_cast<std::uint16_t>(std::min<unsigned>(m->headers[i].msg_len, kSlotBytes));
      s.foreign = false;
      if ((h.msg_flags & MSG_TRUNC) != 0 || m->headers[i].msg_len >= kSlotBytes) {
        ++counters_.truncated;
        s.foreign = true;  // dropped at decode
      }
      const sockaddr_in& from = m->from[i];
      if ((sensor_ip_ != 0 && from.sin_addr.s_addr != sensor_ip_) ||
          (cfg_.sensor_port != 0 && ntohs(from.sin_port) != cfg_.sensor_port)) {
        ++counters_.foreign;
        s.foreign = true;
      }
      for (cmsghdr* c = CMSG_FIRSTHDR(const_cast<msghdr*>(&h)); c != nullptr;
           c = CMSG_NXTHDR(const_cast<msghdr*>(&h), c)) {
        if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
          std::uint32_t drops = 0;
          std::memcpy(&drops, CMSG_DATA(c), sizeof drops);
          counters_.kernel_drops += drops - last_drop_count_;  // a running total per socket
          last_drop_count_ = drops;
        }
      }
    }
    size_ += static_cast<std::size_t>(got);
    if (static_cast<std::size_t>(got) < want) return;  // drained
  }
  ++counters_.ring_full;
}

void UdpSpinningLidar::receive_device() {
  if (device_fd_ < 0) return;
  std::uint8_t buf[1400];
  for (int i = 0; i < 8; ++i) {
    sockaddr_in from{};
    socklen_t len = sizeof from;
    const ssize_t n = ::recvfrom(device_fd_, buf, sizeof buf, MSG_DONTWAIT,
                                 reinterpret_cast<sockaddr*>(&from), &len);
    if (n < 0) return;
    if (sensor_ip_ != 0 && from.sin_addr.s_addr != sensor_ip_) {
      ++counters_.foreign;
      continue;
    }
    // The angles' place in the packet depends on the version the data packets show: until one
    // has been decoded, a DIFOP packet is left for the next (they come every second).
    if (packet_.version == 0) continue;
    lidar::DeviceInfo d;
    if (lidar::decode_difop({buf, static_cast<std::size_t>(n)}, packet_.version, d) !=
        lidar::DifopError::kNone) {
      ++counters_.device_errors;
      continue;
    }
    ++counters_.device_packets;
    cfg_.decoder.rpm = d.rpm;
    info_.rpm = d.rpm;
    cfg_.decoder.elevations_valid = 1;
    std::memcpy(cfg_.decoder.elevation_deg, d.elevation_deg, sizeof d.elevation_deg);
    elevations_stale_ = true;
  }
}

bool UdpSpinningLidar::decode_next() {
  while (size_ > 0) {
    const Slot s = meta_[head_];
    const std::uint8_t* data = slots_ + head_ * kSlotBytes;
    head_ = (head_ + 1) % cfg_.ring_packets;
    --size_;
    if (s.foreign) continue;
    lidar::PacketInfo info;
    std::size_t n = 0;
    const lidar::PacketError e = lidar::decode_packet({data, s.length}, cfg_.decoder, info,
                                                      {points_.data(), points_.size()}, n);
    if (e != lidar::PacketError::kNone) {
      ++counters_.malformed[static_cast<int>(e)];
      continue;
    }
    ++counters_.packets;
    if (info.version != packet_.version || counters_.packets == 1) {
      // The sensor time's period: the hour (VLP-16), the second (C16 v3), the day (v4 / v5).
      const core::TimeNs wrap = info.model == lidar::Model::kVlp16 ? core::from_seconds(3600.0)
                                : info.version == 3                ? core::from_seconds(1.0)
                                                                   : core::from_seconds(86400.0);
      sensor_clock_ = DeviceClock(DeviceClockConfig{2e-4, wrap, wrap / 4});
    }
    if (info.version != packet_.version || info.product != packet_.product)
      elevations_stale_ = true;
    packet_ = info;
    if (elevations_stale_) {
      float el[lidar::kChannels];
      for (std::size_t i = 0; i < lidar::kChannels; ++i)
        el[i] = lidar::elevation_deg(cfg_.decoder, info, i);
      converter_.set_elevations(el);
      elevations_stale_ = false;
    }
    // The packet leaves the sensor after its last firing: its first firing was a packet earlier.
    const core::TimeNs duration = lidar::point_offset_ns(info.model, lidar::kBlocks, 0, 0);
    if (info.sensor_time_valid) {
      const core::TimeNs device =
          sensor_clock_.unwrap(static_cast<core::TimeNs>(info.sensor_time_ns));
      packet_stamp_ = sensor_clock_.observe(device, s.rx - duration);
    } else {
      ++counters_.no_sensor_time;
      packet_stamp_ = s.rx - duration;
    }
    point_count_ = n;
    point_next_ = 0;
    return true;
  }
  return false;
}

core::Status UdpSpinningLidar::read(LidarBatch& batch) {
  if (fd_ < 0) return {core::StatusCode::kUnavailable, "udp lidar not initialised"};
  receive();
  receive_device();
  const core::TimeNs now = clock_.now();
  batch.count = 0;
  batch.sweep_complete = false;
  const std::size_t capacity =
      std::min<std::size_t>(batch.points.size(), info_.max_points_per_batch);
  for (;;) {
    if (point_next_ == point_count_ && !decode_next()) break;
    while (point_next_ < point_count_) {
      if (batch.count == capacity) return core::Status::ok();
      const lidar::RawPoint& rp = points_[point_next_];
      const core::TimeNs t = packet_stamp_ + rp.dt_ns;
      const lidar::SweepAssembler::Place place = sweeps_.place(rp.azimuth);
      if (place == lidar::SweepAssembler::Place::kLate) {
        ++counters_.late_points;
        ++point_next_;
        continue;
      }
      if (place == lidar::SweepAssembler::Place::kNext) {
        // The revolution ended before this point, which opens the next batch (placed again
        // then, it belongs to the current revolution). With nothing in hand the batch is empty:
        // it only says that the sweep closed.
        ++counters_.sweeps;
        batch.sweep_complete = true;
        if (batch.count == 0) batch.stamp = t;
        last_packet_ = now;
        return core::Status::ok();
      }
      if (batch.count == 0) batch.stamp = t;
      LidarPoint& p = batch.points[batch.count++];
      p = converter_.convert(rp);
      p.dt_ns = static_cast<std::int32_t>(t - batch.stamp);
      ++counters_.points;
      ++point_next_;
    }
  }
  if (batch.count > 0) {
    last_packet_ = now;
    silent_ = false;
    return core::Status::ok();
  }
  if (counters_.datagrams > 0 && now - last_packet_ > cfg_.silence_timeout && !silent_) {
    silent_ = true;
    ++counters_.silences;
  }
  if (now - last_packet_ > cfg_.silence_timeout) {
    return {core::StatusCode::kTimeout, "no lidar packets (check the sensor address and port)"};
  }
  return core::Status::no_data();
}

}  // namespace strider::hal::linux_backend
