#pragma once
// A 16-channel spinning lidar (Velodyne VLP-16, Leishen C16) over UDP.
//
// Data packets are received with recvmmsg in batches straight into a preallocated ring of
// packet slots (SO_RCVBUF raised first; SO_RXQ_OVFL reports what the kernel dropped), accepted
// only from the configured sensor address and port, decoded (hal/lidar/packets.hpp) and cut into
// revolutions at the configured azimuth (hal/lidar/sweep.hpp). A C16's device packets (DIFOP) on
// their own port refresh the rpm and the vertical angles. Packet times come from the sensor's
// timestamp mapped onto the host clock (DeviceClock), so a point's time is its firing time.
// Every rejected packet is counted by kind; nothing allocates after init().
#include <cstdint>
#include <string>

#include "strider/core/arena.hpp"
#include "strider/core/fixed_vector.hpp"
#include "strider/hal/clock.hpp"
#include "strider/hal/device_clock.hpp"
#include "strider/hal/lidar/packets.hpp"
#include "strider/hal/lidar/sweep.hpp"
#include "strider/hal/spinning_lidar.hpp"

namespace strider::hal::linux_backend {

struct UdpLidarConfig {
  lidar::DecoderConfig decoder{};
  std::string bind_address;  // empty: every local address
  std::uint16_t data_port = lidar::kDefaultDataPort;
  std::uint16_t device_port = 0;  // C16 DIFOP (2369); 0: not listened to
  std::string sensor_address;     // only packets from here (empty: any sender, counted)
  std::uint16_t sensor_port = 0;  // 0: any source port
  int receive_buffer = 4 << 20;   // bytes asked for SO_RCVBUF
  std::uint16_t cut_azimuth = 0;  // 0.01 deg, wire convention
  std::size_t ring_packets = 256;
  std::size_t batch = 32;  // datagrams per recvmmsg
  std::uint32_t max_points_per_batch = 16 * 2000;
  core::TimeNs silence_timeout = core::from_seconds(1.0);
};

struct UdpLidarCounters {
  std::uint64_t packets = 0;  // decoded
  std::uint64_t datagrams = 0;
  std::uint64_t foreign = 0;    // another sender
  std::uint64_t truncated = 0;  // longer than any lidar packet
  std::uint64_t malformed[static_cast<int>(lidar::PacketError::kCount)] = {};
  std::uint64_t kernel_drops = 0;  // SO_RXQ_OVFL: the socket buffer overflowed
  std::uint64_t ring_full = 0;     // receive stopped: the decoder is behind
  std::uint64_t points = 0;
  std::uint64_t late_points = 0;
  std::uint64_t sweeps = 0;
  std::uint64_t device_packets = 0;
  std::uint64_t device_errors = 0;
  std::uint64_t no_sensor_time = 0;  // stamped with the receive time instead
  std::uint64_t silences = 0;
  std::uint64_t socket_errors = 0;
};

class UdpSpinningLidar final : public SpinningLidar {
 public:
  UdpSpinningLidar(const UdpLidarConfig& cfg, const Clock& clock);
  ~UdpSpinningLidar() override;
  UdpSpinningLidar(const UdpSpinningLidar&) = delete;
  UdpSpinningLidar& operator=(const UdpSpinningLidar&) = delete;
  // Allocates the ring and opens the sockets; the error names the address, port and cause.
  [[nodiscard]] core::Status init(core::Arena& arena);
  [[nodiscard]] const SpinningLidarInfo& info() const override { return info_; }
  [[nodiscard]] core::Status read(LidarBatch& batch) override;
  [[nodiscard]] const UdpLidarCounters& counters() const { return counters_; }
  [[nodiscard]] std::uint16_t data_port() const { return bound_port_; }
  [[nodiscard]] int granted_receive_buffer() const { return granted_rcvbuf_; }
  [[nodiscard]] const std::string& error() const { return error_; }

 private:
  struct Slot {
    std::uint16_t length;
    bool foreign;
    core::TimeNs rx;
  };
  void receive();
  void receive_device();
  [[nodiscard]] bool decode_next();

  UdpLidarConfig cfg_;
  const Clock& clock_;
  SpinningLidarInfo info_{};
  int fd_ = -1;
  int device_fd_ = -1;
  std::uint16_t bound_port_ = 0;
  int granted_rcvbuf_ = 0;
  std::uint32_t sensor_ip_ = 0;  // network order; 0: any
  std::string error_;
  // Ring of packet slots.
  std::uint8_t* slots_ = nullptr;
  core::FixedVector<Slot> meta_;
  std::size_t head_ = 0, size_ = 0;
  static constexpr std::size_t kSlotBytes = 1280;  // > 1212: a longer datagram is seen as such
  // recvmmsg scratch (opaque storage for mmsghdr / iovec / sockaddr / control arrays).
  void* mmsg_ = nullptr;
  // The packet being handed out.
  core::FixedVector<lidar::RawPoint> points_;
  std::size_t point_count_ = 0, point_next_ = 0;
  lidar::PacketInfo packet_{};
  core::TimeNs packet_stamp_ = 0;
  lidar::SweepAssembler sweeps_;
  lidar::PointConverter converter_;
  bool elevations_stale_ = true;  // a new model, version or DIFOP table
  DeviceClock sensor_clock_;
  std::uint32_t last_drop_count_ = 0;
  core::TimeNs last_packet_ = 0;
  bool silent_ = false;
  UdpLidarCounters counters_;
};

}  // namespace strider::hal::linux_backend
