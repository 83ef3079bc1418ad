#include "strider/hal/mavlink/mavlink_imu.hpp"

#include <algorithm>
#include <cmath>

namespace strider::hal::mavlink {
namespace {

constexpr std::uint8_t kMavTypeGcs = 6;
constexpr std::uint8_t kMavAutopilotInvalid = 8;  // the type a GCS or companion announces
constexpr std::uint8_t kAutopilotComponent = 1;
constexpr core::TimeNs kWrap32Ms = static_cast<core::TimeNs>(1LL << 32) * core::kNsPerMs;

void quaternion_from_euler(float roll, float pitch, float yaw, float q[4]) {
  const double cr = std::cos(roll * 0.5), sr = std::sin(roll * 0.5);
  const double cp = std::cos(pitch * 0.5), sp = std::sin(pitch * 0.5);
  const double cy = std::cos(yaw * 0.5), sy = std::sin(yaw * 0.5);
  q[0] = static_cast<float>(cr * cp * cy + sr * sp * sy);
  q[1] = static_cast<float>(sr * cp * cy - cr * sp * sy);
  q[2] = static_cast<float>(cr * sp * cy + sr * cp * sy);
  q[3] = static_cast<float>(cr * cp * sy - sr * sp * cy);
}

}  // namespace

MavlinkImu::MavlinkImu(const MavlinkImuConfig& cfg, ByteStream& link, const Clock& clock)
    : cfg_(cfg),
      link_(link),
      clock_(clock),
      parser_(cfg.parser),
      boot_ms_clock_(DeviceClockConfig{2e-4, kWrap32Ms, core::from_seconds(1.0)}),
      usec_clock_(DeviceClockConfig{2e-4, 0, core::from_seconds(1.0)}),
      system_(cfg.target_system),
      backoff_(cfg.backoff_min) {}

bool MavlinkImu::init(core::Arena& arena) {
  return cfg_.queue > 0 && queue_.init(arena, cfg_.queue);
}

int MavlinkImu::rank(std::uint32_t id) const {
  switch (id) {
    case kHighresImu:
      return 3;
    case kScaledImu:
      return 2;
    case kRawImu:
      return 1;
    default:
      return 0;
  }
}

void MavlinkImu::lose_link(core::TimeNs now) {
  link_.close();
  parser_.reset();
  heard_ = false;
  acked_ = 0;
  source_ = 0;
  next_open_ = now + backoff_;
  backoff_ = std::min(backoff_ * 2, cfg_.backoff_max);
}

void MavlinkImu::poll() {
  const core::TimeNs now = clock_.now();
  if (!link_.is_open()) {
    if (now < next_open_) return;
    if (!link_.open().is_ok()) {
      ++counters_.open_failures;
      next_open_ = now + backoff_;
      backoff_ = std::min(backoff_ * 2, cfg_.backoff_max);
      return;
    }
    ++counters_.reconnects;
    last_rx_ = now;
  }
  std::uint8_t buf[512];
  for (int reads = 0; reads < 16; ++reads) {  // bounded work per call
    std::size_t n = 0;
    if (!link_.read(buf, n).is_ok()) {
      ++counters_.link_errors;
      lose_link(now);
      return;
    }
    if (n == 0) break;
    // The receive time after the read: one taken before it can precede the bytes' arrival
    // (the thread preempted in between), and the device clock's minimum-offset filter would
    // then keep an offset too small, every later stamp too early, for a long time.
    const core::TimeNs rx = clock_.now();
    parser_.feed({buf, n}, frame_, [&](const Frame& f) { handle(f, rx); });
  }
  if (now - last_rx_ > cfg_.silence_timeout) {
    ++counters_.silences;
    lose_link(now);
    return;
  }
  if (heard_ && acked_ != 3 && now - last_request_ >= cfg_.request_period) request_intervals(now);
}

void MavlinkImu::request_intervals(core::TimeNs now) {
  last_request_ = now;
  const auto send = [&](std::uint32_t id, float hz) {
    CommandLong c;
    c.command = kCmdSetMessageInterval;
    c.param[0] = static_cast<float>(id);
    c.param[1] = hz > 0 ? 1e6F / hz : -1.0F;  // microseconds; -1 disables
    c.target_system = system_;
    c.target_component = component_ != 0 ? component_ : kAutopilotComponent;
    std::uint8_t payload[kMaxPayload];
    const std::size_t len = pack(c, payload);
    std::uint8_t out[kMaxFrame];
    const std::size_t n = encode_v2(out, {sequence_++, cfg_.own_system, cfg_.own_component},
                                    kCommandLong, {payload, len});
    if (!link_.write({out, n}).is_ok()) ++counters_.link_errors;
    ++counters_.interval_requests;
  };
  if ((acked_ & 1) == 0 && cfg_.imu_request != 0) send(cfg_.imu_request, cfg_.imu_rate_hz);
  if ((acked_ & 2) == 0 && cfg_.attitude_rate_hz > 0) send(kAttitude, cfg_.attitude_rate_hz);
  if (cfg_.imu_request == 0) acked_ |= 1;
  if (cfg_.attitude_rate_hz <= 0) acked_ |= 2;
}

void MavlinkImu::handle(const Frame& f, core::TimeNs now) {
  if (f.message_id == kHeartbeat) {
    const Heartbeat hb = decode_heartbeat(f);
    // Ground stations and companions announce themselves too; only an autopilot is a source.
    if (hb.type == kMavTypeGcs || hb.autopilot == kMavAutopilotInvalid) return;
    if (system_ == 0) system_ = f.system_id;
    if (f.system_id != system_) {
      ++counters_.foreign_frames;
      return;
    }
    ++counters_.heartbeats;
    last_rx_ = now;
    if (!heard_) {
      heard_ = true;
      component_ = f.component_id;
      backoff_ = cfg_.backoff_min;
      request_intervals(now);
    }
    return;
  }
  if (system_ != 0 && f.system_id != system_) {
    ++counters_.foreign_frames;
    return;
  }
  last_rx_ = now;  // the flight controller is alive (streams may still be on their way)
  switch (f.message_id) {
    case kCommandAck: {
      const CommandAck a = decode_command_ack(f);
      if (a.command != kCmdSetMessageInterval) return;
      if (a.result == 0) {
        ++counters_.interval_acks;
        // Acks do not say which message; both requests go out together, so count them in order.
        acked_ = static_cast<std::uint8_t>((acked_ & 1) != 0 ? acked_ | 2 : acked_ | 1);
      } else {
        ++counters_.interval_refused;
      }
      return;
    }
    case kAttitude: {
      const Attitude a = decode_attitude(f);
      quaternion_from_euler(a.roll, a.pitch, a.yaw, attitude_);
      has_attitude_ = std::isfinite(attitude_[0]) && std::isfinite(attitude_[1]) &&
                      std::isfinite(attitude_[2]) && std::isfinite(attitude_[3]);
      return;
    }
    case kHighresImu: {
      const HighresImu m = decode_highres_imu(f);
      push_sample(static_cast<core::TimeNs>(m.time_usec) * core::kNsPerUs, true, m.acc, m.gyro,
                  now);
      return;
    }
    case kScaledImu: {
      const ScaledImu m = decode_scaled_imu(f);
      float acc[3], gyro[3];
      for (int i = 0; i < 3; ++i) {
        acc[i] = static_cast<float>(m.acc[i]) * 9.80665e-3F;  // mG
        gyro[i] = static_cast<float>(m.gyro[i]) * 1e-3F;      // mrad/s
      }
      push_sample(static_cast<core::TimeNs>(m.time_boot_ms) * core::kNsPerMs, false, acc, gyro,
                  now);
      return;
    }
    case kRawImu: {
      const RawImu m = decode_raw_imu(f);
      float acc[3], gyro[3];
      for (int i = 0; i < 3; ++i) {
        acc[i] = static_cast<float>(m.acc[i]) * cfg_.raw_accel_scale;
        gyro[i] = static_cast<float>(m.gyro[i]) * cfg_.raw_gyro_scale;
      }
      push_sample(static_cast<core::TimeNs>(m.time_usec) * core::kNsPerUs, true, acc, gyro, now);
      return;
    }
    default:
      return;
  }
}

void MavlinkImu::push_sample(core::TimeNs device_ns, bool device_us, const float acc[3],
                             const float gyro[3], core::TimeNs now) {
  const std::uint32_t id = frame_.message_id;
  // One physical sample may arrive as several messages: keep the best stream, fall back to a
  // lesser one only when the best has gone quiet.
  if (source_ != 0 && id != source_ && rank(id) < rank(source_) &&
      now - source_rx_ < cfg_.silence_timeout / 2) {
    return;
  }
  source_ = id;
  source_rx_ = now;
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(acc[i]) || !std::isfinite(gyro[i])) return;  // a NaN is not a sample
  }
  DeviceClock& dc = device_us ? usec_clock_ : boot_ms_clock_;
  const std::uint64_t restarts = dc.restarts();
  ImuSample s;
  s.stamp = dc.observe(dc.unwrap(device_ns), now);
  counters_.device_restarts += dc.restarts() - restarts;
  for (int i = 0; i < 3; ++i) {
    s.accel[i] = acc[i];
    s.gyro[i] = gyro[i];
  }
  s.has_attitude = has_attitude_;
  for (int i = 0; i < 4; ++i) s.attitude[i] = attitude_[i];
  if (!queue_.try_push(s)) {
    ++counters_.samples_dropped;
    return;
  }
  ++counters_.samples;
}

core::Status MavlinkImu::read(std::span<ImuSample> out, std::size_t& count) {
  count = 0;
  if (queue_.capacity() == 0)
    return {core::StatusCode::kUnavailable, "mavlink imu not initialised"};
  poll();
  while (count < out.size() && queue_.try_pop(out[count])) ++count;
  if (count > 0) return core::Status::ok();
  if (!link_.is_open()) return {core::StatusCode::kNotConnected, "mavlink link closed"};
  return core::Status::no_data();
}

}  // namespace strider::hal::mavlink
