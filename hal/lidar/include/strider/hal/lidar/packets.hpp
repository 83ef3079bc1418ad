#pragma once
// MSOP data packets and DIFOP device packets of 16-channel spinning lidars, to the byte:
//
//   Velodyne VLP-16 (and VLP-16 Hi-Res): 1206 bytes = 12 blocks x 100 bytes {FF EE, azimuth u16 LE
//     in 0.01 deg, 32 x (distance u16 LE, reflectivity u8)}, u32 LE microseconds past the hour,
//     return mode (0x37 strongest, 0x38 last, 0x39 dual), product id (0x22, Hi-Res 0x24).
//     Distance unit 2 mm. A block holds two firing sequences of the 16 lasers: 2.304 us per laser,
//     55.296 us per sequence.
//   Leishen C16 v3: the same 1206-byte layout, 2.5 mm units, sub-second microseconds in bytes
//     1200-1203 and the return mode in byte 1204; elevations -15..15 deg interleaved.
//   Leishen C16 v4 / v5: 1212 bytes: the blocks, UTC (y, m, d, h, min, s, then a u32 sub-second in
//     nanoseconds) in 1200-1209, return mode in 1210, model in 1211 (0x10 v4, 0x65 v5); 4 mm
//     units; elevations -16..14 deg interleaved.
//   Dual return: blocks come in pairs that share the azimuth; the even block holds the last return,
//     the odd one the strongest (or the second strongest); an identical pair is one return.
//
// Azimuth on the wire grows clockwise seen from above (0 = the sensor's forward x axis). Decoded
// points carry the wire azimuth; `to_point` turns them into Strider's frame (x forward, y left,
// z up, azimuth counter-clockwise).
//
// Every rejection is by kind: nothing is read past the payload's length, no stale bytes.
#include <cstddef>
#include <cstdint>
#include <span>

#include "strider/core/arena.hpp"
#include "strider/hal/spinning_lidar.hpp"

namespace strider::hal::lidar {

enum class Model : std::uint8_t { kVlp16, kC16 };
enum class ReturnMode : std::uint8_t { kStrongest, kLast, kDual };
enum class ReturnFilter : std::uint8_t { kAll, kStrongest, kLast };  // which of a dual pair to keep

inline constexpr std::size_t kPacketSize = 1206;
inline constexpr std::size_t kC16V4PacketSize = 1212;
inline constexpr std::size_t kBlocks = 12;
inline constexpr std::size_t kBlockSize = 100;
inline constexpr std::size_t kChannels = 16;
inline constexpr std::size_t kPointsPerPacket = kBlocks * 2 * kChannels;  // 384
inline constexpr std::uint16_t kVlp16Product = 0x22;
inline constexpr std::uint16_t kVlp16HiResProduct = 0x24;
inline constexpr std::uint8_t kC16V4Model = 0x10;
inline constexpr std::uint8_t kC16V5Model = 0x65;
inline constexpr std::uint16_t kDefaultDataPort = 2368;
inline constexpr std::uint16_t kDefaultDevicePort = 2369;  // C16 DIFOP (VLP-16: 8308, position)

enum class PacketError : std::uint8_t {
  kNone = 0,
  kLength,        // not 1206 (or, for a C16, 1212) bytes
  kBlockFlag,     // a block does not start with FF EE
  kAzimuth,       // an azimuth >= 36000
  kReturnMode,    // an unknown return-mode byte
  kModel,         // a product / model byte of another sensor
  kDevicePacket,  // a DIFOP packet on the data port
  kCount
};
[[nodiscard]] const char* to_string(PacketError e);

struct DecoderConfig {
  Model model = Model::kVlp16;
  ReturnFilter returns = ReturnFilter::kAll;
  float rpm = 600.0F;        // nominal, for the azimuth step when a packet gives none
  float range_min = 0.2F;    // m; closer returns are dropped
  float range_max = 130.0F;  // m
  // C16 elevations in degrees per channel, from the DIFOP packet (0: the nominal table).
  std::uint16_t elevations_valid = 0;
  float elevation_deg[kChannels] = {};
};

struct RawPoint {
  std::uint16_t azimuth;  // 0.01 deg, wire convention (clockwise), interpolated, < 36000
  std::uint8_t ring;      // channel 0..15 in firing order
  std::uint8_t intensity;
  std::uint8_t return_index;  // 0 single / last, 1 strongest of a dual pair
  std::uint8_t block;
  float distance;      // m
  std::int32_t dt_ns;  // after the packet's first firing
};

struct PacketInfo {
  Model model = Model::kVlp16;
  std::uint8_t version = 0;  // C16: 3, 4 or 5; VLP-16: 0
  std::uint8_t product = 0;
  ReturnMode mode = ReturnMode::kStrongest;
  bool sensor_time_valid = false;
  std::uint64_t sensor_time_ns = 0;  // VLP-16: past the hour; C16 v3: sub-second; v4: UTC of day
  std::uint16_t first_azimuth = 0;
  std::uint16_t last_azimuth = 0;
};

// Nominal elevation of a channel.
[[nodiscard]] float nominal_elevation_deg(Model model, std::uint8_t version, std::uint8_t product,
                                          std::size_t channel);
// Decodes one payload: `out` needs kPointsPerPacket entries; `count` gets the returns kept.
[[nodiscard]] PacketError decode_packet(std::span<const std::uint8_t> payload,
                                        const DecoderConfig& cfg, PacketInfo& info,
                                        std::span<RawPoint> out, std::size_t& count);
// Elevation of a decoded point (the configuration's table, else the nominal one).
[[nodiscard]] float elevation_deg(const DecoderConfig& cfg, const PacketInfo& info,
                                  std::size_t ring);
// Into Strider's frame; `dt_ns` is left to the caller (it is relative to its batch).
[[nodiscard]] LidarPoint to_point(const RawPoint& p, float elevation_deg);

// The same conversion from tables (the azimuth's cosine and sine at 0.01 deg, the channels'
// elevations), for the receive path: no trigonometry per return.
class PointConverter {
 public:
  [[nodiscard]] bool init(core::Arena& arena);  // 288 kB of tables
  void set_elevations(std::span<const float> deg);
  [[nodiscard]] LidarPoint convert(const RawPoint& p) const;

 private:
  float* trig_ = nullptr;  // cos, sin per 0.01 deg
  float cos_el_[kChannels] = {};
  float sin_el_[kChannels] = {};
};

// ---------------------------------------------------------------------------- DIFOP (C16)

inline constexpr std::uint8_t kDifopHeader[4] = {0xA5, 0xFF, 0x00, 0x5A};

enum class DifopError : std::uint8_t { kNone = 0, kLength, kHeader, kRpm, kAngles };
[[nodiscard]] const char* to_string(DifopError e);

struct DeviceInfo {
  std::uint16_t rpm = 0;
  float elevation_deg[kChannels] = {};
  bool utc_valid = false;
  std::uint8_t utc[6] = {};  // year - 2000, month, day, hour, minute, second
};

// `version` 3 reads the angles at byte 245, 4 / 5 at byte 234. Angles more than 1.5 deg from
// the nominal table are a corrupt packet, refused whole.
[[nodiscard]] DifopError decode_difop(std::span<const std::uint8_t> payload, std::uint8_t version,
                                      DeviceInfo& info);

// ---------------------------------------------------------------------------- encoding

// One firing sequence: the 16 channels at one azimuth.
struct Firing {
  std::uint16_t azimuth;      // 0.01 deg, wire convention
  float distance[kChannels];  // m; <= 0: no return
  std::uint8_t intensity[kChannels];
};

struct EncoderConfig {
  Model model = Model::kVlp16;
  std::uint8_t version = 4;                  // C16 only: 3 (1206 bytes) or 4 (1212 bytes)
  ReturnMode mode = ReturnMode::kStrongest;  // dual: each block written twice (one return)
};

// Writes one packet of 24 firings (12 blocks, single return) or 12 (dual); returns its length.
// `sensor_time_ns` goes into the timestamp field of the model.
[[nodiscard]] std::size_t encode_packet(const EncoderConfig& cfg, std::span<const Firing> firings,
                                        std::uint64_t sensor_time_ns, std::span<std::uint8_t> out);
[[nodiscard]] std::size_t encode_difop(std::uint8_t version, std::uint16_t rpm,
                                       std::span<const float> elevation_deg,
                                       std::span<std::uint8_t> out);
// Firings per packet for the encoder: 24, or 12 in dual mode.
[[nodiscard]] constexpr std::size_t firings_per_packet(ReturnMode mode) {
  return mode == ReturnMode::kDual ? kBlocks : kBlocks * 2;
}

// Timing of a firing inside a packet (ns after the first): block period 110.592 us (VLP-16) or
// 100 us (C16), half of it per sequence, 2.304 us (VLP-16) or 3.125 us (C16) per channel.
[[nodiscard]] std::int32_t point_offset_ns(Model model, std::size_t block_slot,
                                           std::size_t sequence, std::size_t channel);

}  // namespace strider::hal::lidar
