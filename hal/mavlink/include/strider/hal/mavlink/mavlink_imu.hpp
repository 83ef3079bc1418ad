#pragma once
// The IMU of a flight controller over MAVLink (serial or UDP, behind a ByteStream).
//
// Once a HEARTBEAT names the flight controller, the driver asks for its IMU and ATTITUDE streams
// with MAV_CMD_SET_MESSAGE_INTERVAL (repeated until COMMAND_ACK accepts them or the data flows).
// It uses the best IMU message that arrives (HIGHRES_IMU, then SCALED_IMU, then RAW_IMU, so one
// physical sample is never reported twice), maps device time to host time with a drift-tracking
// offset (DeviceClock; time_boot_ms wraps at 2^32 ms), attaches the latest ATTITUDE, and queues
// samples in a fixed ring. A lost link or a silent flight controller closes the stream and
// reopens it with back-off.
#include <cstdint>

#include "strider/core/arena.hpp"
#include "strider/core/ring_buffer.hpp"
#include "strider/hal/byte_stream.hpp"
#include "strider/hal/clock.hpp"
#include "strider/hal/device_clock.hpp"
#include "strider/hal/imu.hpp"
#include "strider/hal/mavlink/mavlink.hpp"

namespace strider::hal::mavlink {

struct MavlinkImuConfig {
  std::uint8_t target_system = 0;  // 0: the first autopilot heard
  std::uint8_t own_system = 255;   // Strider's ids in the commands it sends (a GCS-like id)
  std::uint8_t own_component = 191;
  std::uint32_t imu_request = kHighresImu;  // the IMU message asked for (0: ask for none)
  float imu_rate_hz = 200.0F;
  float attitude_rate_hz = 50.0F;
  // RAW_IMU is in sensor units; ArduPilot sends milli-g and milli-rad/s.
  float raw_accel_scale = 9.80665e-3F;  // m/s^2 per unit
  float raw_gyro_scale = 1e-3F;         // rad/s per unit
  ParserConfig parser{};
  core::TimeNs silence_timeout =
      core::from_seconds(2.0);  // nothing from the autopilot (it beats at 1 Hz): reconnect
  core::TimeNs request_period = core::from_seconds(1.0);  // interval requests repeat
  core::TimeNs backoff_min = core::from_ms(100);
  core::TimeNs backoff_max = core::from_seconds(5.0);
  std::size_t queue = 256;  // samples between two reads
};

struct MavlinkImuCounters {
  std::uint64_t samples = 0;
  std::uint64_t samples_dropped = 0;  // the queue was full
  std::uint64_t heartbeats = 0;
  std::uint64_t foreign_frames = 0;  // from another system
  std::uint64_t interval_requests = 0;
  std::uint64_t interval_acks = 0;
  std::uint64_t interval_refused = 0;
  std::uint64_t reconnects = 0;
  std::uint64_t open_failures = 0;
  std::uint64_t link_errors = 0;
  std::uint64_t silences = 0;
  std::uint64_t device_restarts = 0;
};

class MavlinkImu final : public Imu {
 public:
  MavlinkImu(const MavlinkImuConfig& cfg, ByteStream& link, const Clock& clock);
  [[nodiscard]] bool init(core::Arena& arena);
  // Polls the link (never blocks), then copies queued samples.
  [[nodiscard]] core::Status read(std::span<ImuSample> out, std::size_t& count) override;
  // The link work alone (read() calls it); exposed for tests and for a dedicated reader thread.
  void poll();

  [[nodiscard]] const MavlinkImuCounters& counters() const { return counters_; }
  [[nodiscard]] const ParserCounters& parser_counters() const { return parser_.counters(); }
  [[nodiscard]] bool connected() const { return link_.is_open() && heard_; }
  [[nodiscard]] std::uint8_t system_id() const { return system_; }
  [[nodiscard]] std::uint32_t imu_message() const { return source_; }

 private:
  void handle(const Frame& f, core::TimeNs now);
  void push_sample(core::TimeNs device_ns, bool device_us, const float acc[3], const float gyro[3],
                   core::TimeNs now);
  void request_intervals(core::TimeNs now);
  void lose_link(core::TimeNs now);
  [[nodiscard]] int rank(std::uint32_t id) const;

  MavlinkImuConfig cfg_;
  ByteStream& link_;
  const Clock& clock_;
  Parser parser_;
  Frame frame_{};
  core::RingBuffer<ImuSample> queue_;
  DeviceClock boot_ms_clock_;  // time_boot_ms messages
  DeviceClock usec_clock_;     // time_usec messages
  MavlinkImuCounters counters_;
  std::uint8_t system_ = 0;
  std::uint8_t component_ = 0;
  std::uint8_t sequence_ = 0;
  bool heard_ = false;
  std::uint8_t acked_ = 0;      // bit 0: the IMU interval, bit 1: ATTITUDE's
  core::TimeNs source_rx_ = 0;  // last sample of source_
  std::uint32_t source_ = 0;    // the IMU message in use (0: none yet)
  float attitude_[4] = {1, 0, 0, 0};
  bool has_attitude_ = false;
  core::TimeNs last_rx_ = 0;
  core::TimeNs last_request_ = 0;
  core::TimeNs next_open_ = 0;
  core::TimeNs backoff_ = 0;
};

}  // namespace strider::hal::mavlink
