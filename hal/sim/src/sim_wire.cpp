#include "strider/hal/sim/sim_wire.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace strider::hal::sim {

// ---------------------------------------------------------------------------- flight controller

SimMavlinkDevice::SimMavlinkDevice(const SimMavlinkConfig& cfg, const Clock& clock, Imu& source,
                                   const SimBody& body)
    : cfg_(cfg), clock_(clock), source_(source), body_(body), boot_(clock.now()) {}

void SimMavlinkDevice::send(std::uint32_t id, const std::uint8_t* payload, std::size_t len) {
  std::uint8_t frame[mavlink::kMaxFrame];
  const std::size_t n =
      mavlink::encode_v2(frame, {seq_++, cfg_.system_id, cfg_.component_id}, id, {payload, len});
  if (n == 0 || out_n_ + n > sizeof out_) return;  // a full link loses the frame, as a UART would
  std::memcpy(out_ + out_n_, frame, n);
  out_n_ += n;
  ++frames_;
}

void SimMavlinkDevice::receive(std::span<const std::uint8_t> bytes) {
  parser_.feed(bytes, frame_, [&](const mavlink::Frame& f) {
    if (f.message_id != mavlink::kCommandLong) return;
    const mavlink::CommandLong c = mavlink::decode_command_long(f);
    if (c.target_system != cfg_.system_id && c.target_system != 0) return;
    ++commands_;
    mavlink::CommandAck ack{c.command, 3};  // MAV_RESULT_UNSUPPORTED
    if (c.command == mavlink::kCmdSetMessageInterval) {
      const auto id = static_cast<std::uint32_t>(c.param[0]);
      const float hz = c.param[1] > 0 ? 1e6F / c.param[1] : 0.0F;
      if (id == mavlink::kHighresImu) {
        imu_hz_ = hz;
        ack.result = 0;
      } else if (id == mavlink::kAttitude) {
        attitude_hz_ = hz;
        ack.result = 0;
      } else {
        ack.result = 4;  // MAV_RESULT_FAILED: that stream is not offered
      }
    }
    std::uint8_t p[mavlink::kMaxPayload] = {};
    send(mavlink::kCommandAck, p, mavlink::pack(ack, p));
  });
}

std::size_t SimMavlinkDevice::transmit(std::span<std::uint8_t> out) {
  const core::TimeNs now = clock_.now();
  std::uint8_t p[mavlink::kMaxPayload] = {};
  if (now >= next_heartbeat_) {
    next_heartbeat_ = now + core::from_seconds(1.0);
    mavlink::Heartbeat hb;
    hb.type = 10;  // MAV_TYPE_GROUND_ROVER
    hb.autopilot = 3;
    hb.base_mode = 0x81;
    hb.system_status = 4;
    std::memset(p, 0, sizeof p);
    send(mavlink::kHeartbeat, p, mavlink::pack(hb, p));
  }
  // The IMU's samples as they come, thinned to the requested rate.
  std::size_t n = 0;
  if (source_.read(samples_, n).is_ok()) {
    const core::TimeNs min_gap = imu_hz_ > 0 ? static_cast<core::TimeNs>(0.9e9 / imu_hz_) : 0;
    for (std::size_t i = 0; i < n && imu_hz_ > 0; ++i) {
      const ImuSample& s = samples_[i];
      if (last_imu_ >= 0 && s.stamp - last_imu_ < min_gap) continue;
      last_imu_ = s.stamp;
      mavlink::HighresImu m;
      m.time_usec = cfg_.boot_usec + static_cast<std::uint64_t>((s.stamp - boot_) / core::kNsPerUs);
      for (int a = 0; a < 3; ++a) {
        m.acc[a] = s.accel[a];
        m.gyro[a] = s.gyro[a];
      }
      m.temperature = 35.0F;
      m.fields_updated = 0x003F;
      std::memset(p, 0, sizeof p);
      send(mavlink::kHighresImu, p, mavlink::pack(m, p));
    }
  }
  if (attitude_hz_ > 0 && now >= next_attitude_) {
    next_attitude_ = now + static_cast<core::TimeNs>(1e9 / attitude_hz_);
    mavlink::Attitude a;
    a.time_boot_ms = static_cast<std::uint32_t>((now - boot_) / core::kNsPerMs);
    a.yaw = static_cast<float>(body_.pose().yaw);
    std::memset(p, 0, sizeof p);
    send(mavlink::kAttitude, p, mavlink::pack(a, p));
  }
  const std::size_t k = std::min(out.size(), out_n_);
  std::memcpy(out.data(), out_, k);
  std::memmove(out_, out_ + k, out_n_ - k);
  out_n_ -= k;
  return k;
}

// ---------------------------------------------------------------------------- lidar packets

SimLidarPacketizer::SimLidarPacketizer(const SimLidarPacketizerConfig& cfg, SpinningLidar& source)
    : cfg_(cfg), source_(source) {}

bool SimLidarPacketizer::init(core::Arena& arena, std::span<const float> elevation_deg,
                              float azimuth_step_deg, const char*& error) {
  if (elevation_deg.size() != lidar::kChannels) {
    error = "the wire models have 16 channels";
    return false;
  }
  for (std::size_t c = 0; c < lidar::kChannels; ++c) {
    bool found = false;
    for (std::size_t l = 0; l < lidar::kChannels && !found; ++l) {
      const float nominal =
          lidar::nominal_elevation_deg(cfg_.model, cfg_.version, lidar::kVlp16Product, l);
      if (std::fabs(nominal - elevation_deg[c]) < 0.05F) {
        laser_of_[c] = static_cast<std::uint8_t>(l);
        found = true;
      }
    }
    if (!found) {
      error = "the simulated lidar's channel elevations are not the wire model's";
      return false;
    }
  }
  firings_per_rev_ = static_cast<std::uint32_t>(std::lround(360.0 / azimuth_step_deg));
  const SpinningLidarInfo& info = source_.info();
  firing_period_ = static_cast<core::TimeNs>(60e9 / (info.rpm * firings_per_rev_));
  step_centideg_ = azimuth_step_deg * 100.0;
  const std::size_t packet = lidar::kC16V4PacketSize;
  return points_.init(arena, info.max_points_per_batch) &&
         points_.resize(info.max_points_per_batch) && bytes_.init(arena, cfg_.queue * packet) &&
         bytes_.resize(cfg_.queue * packet) && sizes_.init(arena, cfg_.queue) &&
         sizes_.resize(cfg_.queue) && times_.init(arena, cfg_.queue) && times_.resize(cfg_.queue) &&
         firing_period_ > 0;
}

void SimLidarPacketizer::add_firing(core::TimeNs t) {
  if (nfiring_ == 0) first_time_ = t;
  firings_[nfiring_++] = current_;
  if (nfiring_ < lidar::firings_per_packet(lidar::ReturnMode::kStrongest)) return;
  nfiring_ = 0;
  if (count_ == cfg_.queue) {
    ++dropped_;
    return;
  }
  const std::size_t slot = (head_ + count_) % cfg_.queue;
  const std::size_t n = lidar::encode_packet(
      {cfg_.model, cfg_.version, lidar::ReturnMode::kStrongest}, {firings_, lidar::kBlocks * 2},
      static_cast<std::uint64_t>(first_time_),
      {bytes_.data() + slot * lidar::kC16V4PacketSize, lidar::kC16V4PacketSize});
  sizes_[slot] = static_cast<std::uint16_t>(n);
  times_[slot] = first_time_;
  ++count_;
  ++packets_;
}

void SimLidarPacketizer::step() {
  for (;;) {
    LidarBatch batch;
    batch.points = {points_.data(), points_.size()};
    if (!source_.read(batch).is_ok()) return;
    for (std::uint32_t i = 0; i < batch.count; ++i) {
      const LidarPoint& p = batch.points[i];
      const core::TimeNs t = batch.stamp + p.dt_ns;
      // Strider's azimuth turns counter-clockwise; the wire's clockwise (the sensor's turning).
      const int wire_az = (36000 - p.azimuth_centideg) % 36000;
      const auto index =
          static_cast<std::int64_t>(std::lround(wire_az / step_centideg_)) % firings_per_rev_;
      if (index != current_index_) {
        // Close the firing in hand, then empty ones for columns that had no return at all
        // (a bounded number: a longer gap is a stopped source, not empty sky).
        if (current_index_ >= 0) {
          add_firing(current_time_);
          const std::int64_t gap = (index - current_index_ + firings_per_rev_) % firings_per_rev_;
          for (std::int64_t g = 1; g < gap && g < 64; ++g) {
            current_ = lidar::Firing{};
            const std::int64_t k = (current_index_ + g) % firings_per_rev_;
            current_.azimuth = static_cast<std::uint16_t>(
                std::lround(static_cast<double>(k) * step_centideg_) % 36000);
            add_firing(current_time_ + g * firing_period_);
          }
        }
        current_ = lidar::Firing{};
        current_index_ = index;
        current_time_ = t;
        current_.azimuth = static_cast<std::uint16_t>(wire_az);
      }
      const float r = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
      const std::uint8_t l = laser_of_[p.ring % lidar::kChannels];
      current_.distance[l] = std::isfinite(r) ? r : 0.0F;
      current_.intensity[l] = static_cast<std::uint8_t>(std::clamp(p.intensity, 0.0F, 255.0F));
    }
  }
}

bool SimLidarPacketizer::pop(std::span<std::uint8_t> out, std::size_t& size,
                             core::TimeNs& first_firing) {
  if (count_ == 0) return false;
  size = sizes_[head_];
  if (out.size() < size) return false;
  std::memcpy(out.data(), bytes_.data() + head_ * lidar::kC16V4PacketSize, size);
  first_firing = times_[head_];
  head_ = (head_ + 1) % cfg_.queue;
  --count_;
  return true;
}

}  // namespace strider::hal::sim
