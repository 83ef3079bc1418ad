#pragma once
// The wire-level simulation's devices: what a flight controller and a spinning lidar put on
// their wires, made from the simulated sensors, so Strider's Linux drivers can run against them
// (the SCIP scanner is sim_scip.hpp).
//
//   SimMavlinkDevice   a flight controller over MAVLink 2: HEARTBEAT at 1 Hz; HIGHRES_IMU and
//                      ATTITUDE only once SET_MESSAGE_INTERVAL asks for them (answered with
//                      COMMAND_ACK), like a link whose stream rates start at zero.
//   SimLidarPacketizer the simulated spinning lidar's firings as VLP-16 or C16 data packets,
//                      channels mapped onto the model's interleaved order, azimuth turned to
//                      the wire's clockwise sense, the sensor time of the first firing stamped.
#include <cstdint>
#include <span>

#include "strider/core/arena.hpp"
#include "strider/core/fixed_vector.hpp"
#include "strider/hal/clock.hpp"
#include "strider/hal/imu.hpp"
#include "strider/hal/lidar/packets.hpp"
#include "strider/hal/mavlink/mavlink.hpp"
#include "strider/hal/sim/sim_body.hpp"
#include "strider/hal/spinning_lidar.hpp"

namespace strider::hal::sim {

struct SimMavlinkConfig {
  std::uint8_t system_id = 1;
  std::uint8_t component_id = 1;
  std::uint64_t boot_usec = 0;  // device clock at power-on
};

class SimMavlinkDevice {
 public:
  SimMavlinkDevice(const SimMavlinkConfig& cfg, const Clock& clock, Imu& source,
                   const SimBody& body);
  void receive(std::span<const std::uint8_t> bytes);  // from the host
  std::size_t transmit(std::span<std::uint8_t> out);  // what is due, up to out.size()
  [[nodiscard]] std::uint64_t frames_sent() const { return frames_; }
  [[nodiscard]] std::uint64_t commands() const { return commands_; }
  [[nodiscard]] float imu_rate_hz() const { return imu_hz_; }

 private:
  void send(std::uint32_t id, const std::uint8_t* payload, std::size_t len);
  SimMavlinkConfig cfg_;
  const Clock& clock_;
  Imu& source_;
  const SimBody& body_;
  mavlink::Parser parser_;
  mavlink::Frame frame_{};
  std::uint8_t out_[8192] = {};
  std::size_t out_n_ = 0;
  std::uint8_t seq_ = 0;
  core::TimeNs boot_ = 0;
  core::TimeNs next_heartbeat_ = 0;
  core::TimeNs next_attitude_ = 0;
  core::TimeNs last_imu_ = -1;
  float imu_hz_ = 0.0F;  // 0: not streamed
  float attitude_hz_ = 0.0F;
  std::uint64_t frames_ = 0;
  std::uint64_t commands_ = 0;
  ImuSample samples_[64] = {};
};

struct SimLidarPacketizerConfig {
  lidar::Model model = lidar::Model::kC16;
  std::uint8_t version = 3;  // C16 only
  std::size_t queue = 64;    // packets
};

class SimLidarPacketizer {
 public:
  SimLidarPacketizer(const SimLidarPacketizerConfig& cfg, SpinningLidar& source);
  // Maps the source's channels (elevations `elevation_deg`, firing every `azimuth_step_deg`)
  // onto the model's; false with `error` when they cannot be (another channel layout).
  [[nodiscard]] bool init(core::Arena& arena, std::span<const float> elevation_deg,
                          float azimuth_step_deg, const char*& error);
  // Reads what the source has produced and queues its packets.
  void step();
  // The oldest queued packet; false when none. `first_firing` is its sim time.
  [[nodiscard]] bool pop(std::span<std::uint8_t> out, std::size_t& size,
                         core::TimeNs& first_firing);
  [[nodiscard]] std::uint64_t packets() const { return packets_; }
  [[nodiscard]] std::uint64_t dropped() const { return dropped_; }  // the queue was full

 private:
  void add_firing(core::TimeNs t);

  SimLidarPacketizerConfig cfg_;
  SpinningLidar& source_;
  std::uint8_t laser_of_[lidar::kChannels] = {};  // wire laser per source channel
  std::uint32_t firings_per_rev_ = 0;
  core::TimeNs firing_period_ = 0;
  double step_centideg_ = 0;
  core::FixedVector<LidarPoint> points_;
  lidar::Firing firings_[lidar::kBlocks * 2] = {};
  std::size_t nfiring_ = 0;
  core::TimeNs first_time_ = 0;
  lidar::Firing current_{};
  std::int64_t current_index_ = -1;
  core::TimeNs current_time_ = 0;
  // Packet queue.
  core::FixedVector<std::uint8_t> bytes_;
  core::FixedVector<std::uint16_t> sizes_;
  core::FixedVector<core::TimeNs> times_;
  std::size_t head_ = 0, count_ = 0;
  std::uint64_t packets_ = 0, dropped_ = 0;
};

}  // namespace strider::hal::sim
