#pragma once
// MAVLink v1 / v2 framing and the messages an IMU source sends (common.xml): a byte-at-a-time
// parser that never allocates, resynchronises from the byte after a false start, zero-fills
// trimmed payloads and counts every kind of rejected input; and an encoder for the messages
// Strider sends (COMMAND_LONG) and the simulated flight controller emits.
#include <cstddef>
#include <cstdint>
#include <span>

namespace strider::hal::mavlink {

inline constexpr std::uint8_t kMagicV1 = 0xFE;
inline constexpr std::uint8_t kMagicV2 = 0xFD;
inline constexpr std::uint8_t kIncompatSigned = 0x01;
inline constexpr std::size_t kSignatureLength = 13;
inline constexpr std::size_t kMaxPayload = 255;
inline constexpr std::size_t kMaxFrame = 10 + kMaxPayload + 2 + kSignatureLength;  // 280

// Message ids (common.xml).
inline constexpr std::uint32_t kHeartbeat = 0;
inline constexpr std::uint32_t kScaledImu = 26;
inline constexpr std::uint32_t kRawImu = 27;
inline constexpr std::uint32_t kAttitude = 30;
inline constexpr std::uint32_t kCommandLong = 76;
inline constexpr std::uint32_t kCommandAck = 77;
inline constexpr std::uint32_t kHighresImu = 105;
inline constexpr std::uint16_t kCmdSetMessageInterval = 511;

struct MessageInfo {
  std::uint32_t id;
  std::uint8_t crc_extra;
  std::uint8_t min_length;  // the base fields
  std::uint8_t max_length;  // with extensions
};
// The definition of a known message, or nullptr.
[[nodiscard]] const MessageInfo* find_message(std::uint32_t id);

// CRC-16/MCRF4XX (X.25 polynomial, reflected, initial 0xFFFF, no final xor).
inline constexpr std::uint16_t kCrcInit = 0xFFFF;
[[nodiscard]] std::uint16_t crc_accumulate(std::uint8_t byte, std::uint16_t crc);
[[nodiscard]] std::uint16_t crc_calculate(std::span<const std::uint8_t> bytes,
                                          std::uint16_t crc = kCrcInit);

struct Frame {
  std::uint8_t version = 2;  // 1 or 2
  std::uint8_t length = 0;   // payload bytes as sent (possibly zero-trimmed)
  std::uint8_t incompat = 0;
  std::uint8_t compat = 0;
  std::uint8_t sequence = 0;
  std::uint8_t system_id = 0;
  std::uint8_t component_id = 0;
  std::uint32_t message_id = 0;
  bool is_signed = false;
  std::uint8_t payload[kMaxPayload] = {};  // zero-filled past `length`
};

struct ParserCounters {
  std::uint64_t frames = 0;  // accepted, CRC good
  std::uint64_t v1_frames = 0;
  std::uint64_t crc_errors = 0;
  std::uint64_t unknown_messages = 0;  // framed but not in the table: skipped whole
  std::uint64_t bad_incompat = 0;      // incompat bits Strider does not support
  std::uint64_t signed_refused = 0;
  std::uint64_t signed_accepted = 0;
  std::uint64_t bytes_discarded = 0;  // outside any accepted or skipped frame
  std::uint64_t sequence_gaps = 0;    // frames lost between two from one source
};

struct ParserConfig {
  bool accept_signed = false;  // signatures are not verified (no key store): accept or refuse
  bool accept_v1 = true;
};

class Parser {
 public:
  explicit Parser(const ParserConfig& cfg = {}) : cfg_(cfg) {}
  // Feeds one byte; true when `out` now holds a complete, checked frame of a known message.
  [[nodiscard]] bool push(std::uint8_t byte, Frame& out);
  // A further frame already buffered (after a resynchronisation several can complete at once):
  // call until false after every push.
  [[nodiscard]] bool next(Frame& out);
  template <class OnFrame>
  void feed(std::span<const std::uint8_t> bytes, Frame& scratch, OnFrame&& on_frame) {
    for (const std::uint8_t b : bytes) {
      if (push(b, scratch)) on_frame(scratch);
      while (next(scratch)) on_frame(scratch);
    }
  }
  [[nodiscard]] const ParserCounters& counters() const { return counters_; }
  void reset() { n_ = 0; }

 private:
  enum class Verdict : std::uint8_t { kNeedMore, kFrame, kSkip, kReject };
  Verdict examine(Frame& out, std::size_t& consumed);
  void drop_front(std::size_t n);
  void note_sequence(const Frame& f);

  ParserConfig cfg_;
  ParserCounters counters_;
  std::uint8_t buf_[kMaxFrame] = {};
  std::size_t n_ = 0;
  struct Source {
    std::uint16_t key;
    std::uint8_t last_seq;
  };
  static constexpr std::size_t kSources = 8;
  Source sources_[kSources] = {};
  std::size_t source_count_ = 0;
};

struct Header {
  std::uint8_t sequence = 0;
  std::uint8_t system_id = 1;
  std::uint8_t component_id = 1;
};

// Writes a v2 frame (payload zero-trimmed as the reference library does, at least one byte) into
// `out`; returns its length, 0 when `out` is too small or the message unknown.
[[nodiscard]] std::size_t encode_v2(std::span<std::uint8_t> out, const Header& h,
                                    std::uint32_t message_id,
                                    std::span<const std::uint8_t> payload);
// A v1 frame (message ids below 256); untrimmed.
[[nodiscard]] std::size_t encode_v1(std::span<std::uint8_t> out, const Header& h,
                                    std::uint32_t message_id,
                                    std::span<const std::uint8_t> payload);

// ---------------------------------------------------------------------------- messages

struct Heartbeat {
  std::uint32_t custom_mode = 0;
  std::uint8_t type = 0, autopilot = 0, base_mode = 0, system_status = 0, mavlink_version = 3;
};
struct RawImu {  // raw sensor units (ArduPilot: mG, mrad/s, mGauss)
  std::uint64_t time_usec = 0;
  std::int16_t acc[3] = {}, gyro[3] = {}, mag[3] = {};
  std::uint8_t id = 0;
  std::int16_t temperature = 0;  // cdegC, 0 = not provided
};
struct ScaledImu {  // mG, mrad/s, mGauss
  std::uint32_t time_boot_ms = 0;
  std::int16_t acc[3] = {}, gyro[3] = {}, mag[3] = {};
  std::int16_t temperature = 0;
};
struct HighresImu {  // m/s^2, rad/s, gauss
  std::uint64_t time_usec = 0;
  float acc[3] = {}, gyro[3] = {}, mag[3] = {};
  float abs_pressure = 0, diff_pressure = 0, pressure_alt = 0, temperature = 0;
  std::uint16_t fields_updated = 0;
  std::uint8_t id = 0;
};
struct Attitude {  // rad, rad/s
  std::uint32_t time_boot_ms = 0;
  float roll = 0, pitch = 0, yaw = 0, rollspeed = 0, pitchspeed = 0, yawspeed = 0;
};
struct CommandLong {
  float param[7] = {};
  std::uint16_t command = 0;
  std::uint8_t target_system = 0, target_component = 0, confirmation = 0;
};
struct CommandAck {
  std::uint16_t command = 0;
  std::uint8_t result = 0;
};

// Decoders read a frame of the matching id (zero-filled payload: always safe).
[[nodiscard]] Heartbeat decode_heartbeat(const Frame& f);
[[nodiscard]] RawImu decode_raw_imu(const Frame& f);
[[nodiscard]] ScaledImu decode_scaled_imu(const Frame& f);
[[nodiscard]] HighresImu decode_highres_imu(const Frame& f);
[[nodiscard]] Attitude decode_attitude(const Frame& f);
[[nodiscard]] CommandLong decode_command_long(const Frame& f);
[[nodiscard]] CommandAck decode_command_ack(const Frame& f);

// Encoders write the full (untrimmed) payload and return its length.
std::size_t pack(const Heartbeat& m, std::span<std::uint8_t, kMaxPayload> p);
std::size_t pack(const RawImu& m, std::span<std::uint8_t, kMaxPayload> p);
std::size_t pack(const ScaledImu& m, std::span<std::uint8_t, kMaxPayload> p);
std::size_t pack(const HighresImu& m, std::span<std::uint8_t, kMaxPayload> p);
std::size_t pack(const Attitude& m, std::span<std::uint8_t, kMaxPayload> p);
std::size_t pack(const CommandLong& m, std::span<std::uint8_t, kMaxPayload> p);
std::size_t pack(const CommandAck& m, std::span<std::uint8_t, kMaxPayload> p);

}  // namespace strider::hal::mavlink
