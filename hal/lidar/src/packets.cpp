#include "strider/hal/lidar/packets.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace strider::hal::lidar {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

std::uint16_t le16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | p[1] << 8);
}
std::uint32_t le32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
         static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}
std::uint32_t be32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) << 24 | static_cast<std::uint32_t>(p[1]) << 16 |
         static_cast<std::uint32_t>(p[2]) << 8 | static_cast<std::uint32_t>(p[3]);
}
// Two's complement, the whole 16-bit range (a reference driver subtracts 65535).
std::int16_t be16s(const std::uint8_t* p) {
  const auto u = static_cast<std::uint16_t>(p[0] << 8 | p[1]);
  return static_cast<std::int16_t>(u >= 0x8000 ? static_cast<int>(u) - 0x10000 : u);
}
void put_le16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
void put_le32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void put_be32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (24 - 8 * i));
}

struct Timing {
  std::int32_t block_ns, sequence_ns, channel_ns;
};
constexpr Timing timing(Model m) {
  return m == Model::kVlp16 ? Timing{110'592, 55'296, 2'304} : Timing{100'000, 50'000, 3'125};
}

double distance_unit(Model m, std::uint8_t version) {
  if (m == Model::kVlp16) return 0.002;
  return version >= 4 ? 0.004 : 0.0025;
}

// 0x37 strongest, 0x38 last, 0x39 dual; Leishen firmware may also leave 0 (single).
bool return_mode(std::uint8_t b, bool zero_is_single, ReturnMode& out) {
  if (b == 0x39) {
    out = ReturnMode::kDual;
  } else if (b == 0x37 || (zero_is_single && b == 0x00)) {
    out = ReturnMode::kStrongest;
  } else if (b == 0x38) {
    out = ReturnMode::kLast;
  } else {
    return false;
  }
  return true;
}

}  // namespace

const char* to_string(PacketError e) {
  switch (e) {
    case PacketError::kNone:
      return "ok";
    case PacketError::kLength:
      return "wrong length";
    case PacketError::kBlockFlag:
      return "bad block flag";
    case PacketError::kAzimuth:
      return "azimuth out of range";
    case PacketError::kReturnMode:
      return "unknown return mode";
    case PacketError::kModel:
      return "another sensor model";
    case PacketError::kDevicePacket:
      return "device packet on the data port";
    case PacketError::kCount:
      break;
  }
  return "?";
}

const char* to_string(DifopError e) {
  switch (e) {
    case DifopError::kNone:
      return "ok";
    case DifopError::kLength:
      return "wrong length";
    case DifopError::kHeader:
      return "bad header";
    case DifopError::kRpm:
      return "rpm zero or out of range";
    case DifopError::kAngles:
      return "vertical angles off the nominal table";
  }
  return "?";
}

float nominal_elevation_deg(Model model, std::uint8_t version, std::uint8_t product,
                            std::size_t channel) {
  const auto l = static_cast<int>(channel % kChannels);
  if (model == Model::kVlp16 && product == kVlp16HiResProduct) {
    // +-10 deg in 4/3 deg steps, interleaved like the VLP-16.
    const int k = (l % 2 == 0) ? l / 2 : 8 + l / 2;  // rank from the bottom
    return static_cast<float>(-10.0 + k * (20.0 / 15.0));
  }
  if (model == Model::kC16 && version >= 4) return static_cast<float>(l % 2 == 0 ? -16 + l : l - 1);
  return static_cast<float>(l % 2 == 0 ? -15 + l : l);
}

std::int32_t point_offset_ns(Model model, std::size_t block_slot, std::size_t sequence,
                             std::size_t channel) {
  const Timing t = timing(model);
  return static_cast<std::int32_t>(block_slot) * t.block_ns +
         static_cast<std::int32_t>(sequence) * t.sequence_ns +
         static_cast<std::int32_t>(channel) * t.channel_ns;
}

PacketError decode_packet(std::span<const std::uint8_t> payload, const DecoderConfig& cfg,
                          PacketInfo& info, std::span<RawPoint> out, std::size_t& count) {
  count = 0;
  info = PacketInfo{};
  info.model = cfg.model;
  const std::size_t n = payload.size();
  const std::uint8_t* p = payload.data();
  if (n >= 4 && std::memcmp(p, kDifopHeader, 4) == 0) return PacketError::kDevicePacket;
  if (cfg.model == Model::kVlp16) {
    if (n != kPacketSize) return PacketError::kLength;
    info.product = p[1205];
    if (info.product != kVlp16Product && info.product != kVlp16HiResProduct)
      return PacketError::kModel;
    if (!return_mode(p[1204], false, info.mode)) return PacketError::kReturnMode;
    const std::uint32_t us = le32(p + 1200);
    info.sensor_time_valid = us < 3'600'000'000U;  // microseconds past the hour
    info.sensor_time_ns = static_cast<std::uint64_t>(us) * 1000U;
  } else {
    if (n == kPacketSize) {
      info.version = 3;  // bytes 1205+ of this payload do not exist: nothing is read there
      if (!return_mode(p[1204], true, info.mode)) return PacketError::kReturnMode;
      const std::uint32_t us = le32(p + 1200);
      info.sensor_time_valid = us < 1'000'000U;
      info.sensor_time_ns = static_cast<std::uint64_t>(us) * 1000U;
    } else if (n == kC16V4PacketSize) {
      info.product = p[1211];
      if (info.product == kC16V4Model) {
        info.version = 4;
      } else if (info.product == kC16V5Model) {
        info.version = 5;
      } else {
        return PacketError::kModel;
      }
      if (!return_mode(p[1210], true, info.mode)) return PacketError::kReturnMode;
      const std::uint8_t hh = p[1203], mm = p[1204], ss = p[1205];
      const std::uint32_t sub = be32(p + 1206);
      info.sensor_time_valid = hh < 24 && mm < 60 && ss <= 60 && sub < 1'000'000'000U;
      info.sensor_time_ns =
          (static_cast<std::uint64_t>(hh) * 3600U + static_cast<std::uint64_t>(mm) * 60U + ss) *
              1'000'000'000ULL +
          sub;
    } else {
      return PacketError::kLength;
    }
  }
  // Validate every block before any point is written: a bad packet is dropped whole.
  std::uint16_t az[kBlocks];
  for (std::size_t b = 0; b < kBlocks; ++b) {
    const std::uint8_t* blk = p + b * kBlockSize;
    if (blk[0] != 0xFF || blk[1] != 0xEE) return PacketError::kBlockFlag;
    az[b] = le16(blk + 2);
    if (az[b] >= 36000) return PacketError::kAzimuth;
  }
  if (out.size() < kPointsPerPacket) return PacketError::kLength;
  info.first_azimuth = az[0];
  info.last_azimuth = az[kBlocks - 1];

  const bool dual = info.mode == ReturnMode::kDual;
  const std::size_t stride = dual ? 2 : 1;  // the next block at a new azimuth
  const Timing t = timing(cfg.model);
  // Azimuth advance per block from the rate, the fallback for a zero, backwards or huge step.
  const double nominal = std::max(1.0, cfg.rpm / 60.0 * 36000.0 * t.block_ns * 1e-9);
  const double max_step = std::max(200.0, 4.0 * nominal);
  double diffs[kBlocks];
  double last_good = nominal;
  bool have_good = false;
  for (std::size_t b = 0; b < kBlocks; ++b) {
    double d = -1.0;
    if (b + stride < kBlocks) {
      d = static_cast<double>((az[b + stride] + 36000 - az[b]) % 36000);  // wrap-safe
      if (d <= 0.0 || d > max_step) d = -1.0;
    }
    if (d < 0.0) {
      d = last_good;  // the end of the packet or a bad step: the previous good one
    } else {
      if (!have_good) {
        for (std::size_t k = 0; k < b; ++k) diffs[k] = d;  // blocks before the first good step
      }
      have_good = true;
      last_good = d;
    }
    diffs[b] = d;
  }

  // Integer arithmetic from here: no division or rounding per return but one per block.
  const double unit_d = distance_unit(cfg.model, info.version);
  const auto unit = static_cast<float>(unit_d);
  const auto raw_min = static_cast<std::uint32_t>(std::max(1.0, std::ceil(cfg.range_min / unit_d)));
  const auto raw_max =
      static_cast<std::uint32_t>(std::min(65534.0, std::floor(cfg.range_max / unit_d)));
  const std::int64_t block_ns = t.block_ns;
  for (std::size_t b = 0; b < kBlocks; ++b) {
    const std::uint8_t* blk = p + b * kBlockSize;
    const std::size_t slot = dual ? b / 2 : b;
    const bool odd = dual && (b % 2 == 1);
    if (dual && cfg.returns == ReturnFilter::kLast && odd) continue;  // (single: one kind)
    const std::int64_t diff = std::llround(diffs[b]);
    const std::int64_t base = static_cast<std::int64_t>(az[b]) * block_ns + block_ns / 2;
    const auto slot_ns = static_cast<std::int32_t>(slot) * t.block_ns;
    for (std::size_t s = 0; s < 2; ++s) {
      for (std::size_t l = 0; l < kChannels; ++l) {
        const std::uint8_t* r = blk + 4 + (s * kChannels + l) * 3;
        const std::uint16_t raw = le16(r);
        if (raw < raw_min || raw > raw_max) continue;  // 0: no return; 0xFFFF: invalid
        if (dual) {
          const std::uint8_t* mate = odd ? r - kBlockSize : r + kBlockSize;
          const bool same = le16(mate) == raw && mate[2] == r[2];
          if (odd && same) continue;  // one return, already taken from the even block
          if (!odd && !same && cfg.returns == ReturnFilter::kStrongest) continue;
        }
        const std::int32_t within = static_cast<std::int32_t>(s) * t.sequence_ns +
                                    static_cast<std::int32_t>(l) * t.channel_ns;
        const std::int64_t a = (base + diff * within) / block_ns;  // rounded: + half a block
        RawPoint& pt = out[count++];
        pt.azimuth = static_cast<std::uint16_t>(a % 36000);
        pt.ring = static_cast<std::uint8_t>(l);
        pt.intensity = r[2];
        pt.return_index = odd ? 1 : 0;
        pt.block = static_cast<std::uint8_t>(b);
        pt.distance = static_cast<float>(raw) * unit;
        pt.dt_ns = slot_ns + within;
      }
    }
  }
  return PacketError::kNone;
}

float elevation_deg(const DecoderConfig& cfg, const PacketInfo& info, std::size_t ring) {
  if (cfg.elevations_valid != 0) return cfg.elevation_deg[ring % kChannels];
  return nominal_elevation_deg(info.model, info.version, info.product, ring);
}

LidarPoint to_point(const RawPoint& p, float elevation) {
  const double az = p.azimuth * 0.01 * kDegToRad;  // clockwise
  const double el = elevation * kDegToRad;
  const double xy = p.distance * std::cos(el);
  LidarPoint out{};
  out.x = static_cast<float>(xy * std::cos(az));
  out.y = static_cast<float>(-xy * std::sin(az));
  out.z = static_cast<float>(p.distance * std::sin(el));
  out.intensity = p.intensity;
  out.ring = p.ring;
  out.azimuth_centideg = static_cast<std::uint16_t>((36000 - p.azimuth) % 36000);
  out.dt_ns = 0;
  return out;
}

bool PointConverter::init(core::Arena& arena) {
  trig_ = arena.allocate<float>(std::size_t{2} * 36000);
  if (trig_ == nullptr) return false;
  for (std::size_t a = 0; a < 36000; ++a) {
    const double rad = static_cast<double>(a) * 0.01 * kDegToRad;
    trig_[2 * a] = static_cast<float>(std::cos(rad));
    trig_[2 * a + 1] = static_cast<float>(std::sin(rad));
  }
  return true;
}

void PointConverter::set_elevations(std::span<const float> deg) {
  for (std::size_t i = 0; i < kChannels && i < deg.size(); ++i) {
    cos_el_[i] = static_cast<float>(std::cos(deg[i] * kDegToRad));
    sin_el_[i] = static_cast<float>(std::sin(deg[i] * kDegToRad));
  }
}

LidarPoint PointConverter::convert(const RawPoint& p) const {
  const std::size_t at = std::size_t{2} * p.azimuth;
  const float c = trig_[at], s = trig_[at + 1];
  const float xy = p.distance * cos_el_[p.ring];
  LidarPoint out{};
  out.x = xy * c;
  out.y = -xy * s;  // clockwise on the wire
  out.z = p.distance * sin_el_[p.ring];
  out.intensity = p.intensity;
  out.ring = p.ring;
  out.azimuth_centideg = static_cast<std::uint16_t>(p.azimuth == 0 ? 0 : 36000 - p.azimuth);
  out.dt_ns = 0;
  return out;
}

// ---------------------------------------------------------------------------- DIFOP

DifopError decode_difop(std::span<const std::uint8_t> payload, std::uint8_t version,
                        DeviceInfo& info) {
  info = DeviceInfo{};
  const std::size_t angles_at = version >= 4 ? 234 : 245;
  if (payload.size() != kPacketSize) return DifopError::kLength;
  const std::uint8_t* p = payload.data();
  if (std::memcmp(p, kDifopHeader, 4) != 0) return DifopError::kHeader;
  info.rpm = static_cast<std::uint16_t>(p[8] << 8 | p[9]);
  if (info.rpm == 0 || info.rpm > 1200) return DifopError::kRpm;
  // The nominal table of the version; a v3 unit may also be the +-10 deg variant.
  bool near_main = true, near_narrow = version < 4;
  for (std::size_t i = 0; i < kChannels; ++i) {
    const float a = be16s(p + angles_at + 2 * i) * 0.01F;
    near_main =
        near_main && std::fabs(a - nominal_elevation_deg(Model::kC16, version, 0, i)) <= 1.5F;
    near_narrow =
        near_narrow &&
        std::fabs(a - nominal_elevation_deg(Model::kVlp16, 0, kVlp16HiResProduct, i)) <= 1.5F;
    info.elevation_deg[i] = a;
  }
  if (!near_main && !near_narrow) return DifopError::kAngles;
  const std::uint8_t* u = p + 52;  // year, month, day, hour, minute, second
  info.utc_valid =
      u[1] >= 1 && u[1] <= 12 && u[2] >= 1 && u[2] <= 31 && u[3] < 24 && u[4] < 60 && u[5] <= 60;
  std::memcpy(info.utc, u, 6);
  return DifopError::kNone;
}

// ---------------------------------------------------------------------------- encoding

std::size_t encode_packet(const EncoderConfig& cfg, std::span<const Firing> firings,
                          std::uint64_t sensor_time_ns, std::span<std::uint8_t> out) {
  const bool dual = cfg.mode == ReturnMode::kDual;
  const bool v4 = cfg.model == Model::kC16 && cfg.version >= 4;
  const std::size_t size = v4 ? kC16V4PacketSize : kPacketSize;
  if (out.size() < size || firings.size() != firings_per_packet(cfg.mode)) return 0;
  std::memset(out.data(), 0, size);
  std::uint8_t* p = out.data();
  const double unit =
      distance_unit(cfg.model, v4 ? cfg.version : (cfg.model == Model::kC16 ? 3 : 0));
  for (std::size_t b = 0; b < kBlocks; ++b) {
    std::uint8_t* blk = p + b * kBlockSize;
    blk[0] = 0xFF;
    blk[1] = 0xEE;
    const std::size_t first = dual ? (b / 2) * 2 : b * 2;
    put_le16(blk + 2, firings[first].azimuth);
    for (std::size_t s = 0; s < 2; ++s) {
      const Firing& f = firings[first + s];
      for (std::size_t l = 0; l < kChannels; ++l) {
        std::uint8_t* r = blk + 4 + (s * kChannels + l) * 3;
        const double d = f.distance[l];
        const long raw = d > 0.0 ? std::lround(d / unit) : 0;
        put_le16(r, static_cast<std::uint16_t>(std::clamp<long>(raw, 0, 0xFFFE)));
        r[2] = f.intensity[l];
      }
    }
  }
  const std::uint8_t mode_byte =
      cfg.mode == ReturnMode::kDual ? 0x39 : (cfg.mode == ReturnMode::kLast ? 0x38 : 0x37);
  if (cfg.model == Model::kVlp16) {
    put_le32(p + 1200, static_cast<std::uint32_t>((sensor_time_ns / 1000U) % 3'600'000'000ULL));
    p[1204] = mode_byte;
    p[1205] = kVlp16Product;
  } else if (!v4) {
    put_le32(p + 1200, static_cast<std::uint32_t>((sensor_time_ns / 1000U) % 1'000'000U));
    p[1204] = mode_byte;
  } else {
    const std::uint64_t day_ns = sensor_time_ns % (86400ULL * 1'000'000'000ULL);
    const std::uint64_t secs = day_ns / 1'000'000'000ULL;
    p[1200] = 26;  // year - 2000
    p[1201] = 1;
    p[1202] = 1;
    p[1203] = static_cast<std::uint8_t>(secs / 3600);
    p[1204] = static_cast<std::uint8_t>(secs / 60 % 60);
    p[1205] = static_cast<std::uint8_t>(secs % 60);
    put_be32(p + 1206, static_cast<std::uint32_t>(day_ns % 1'000'000'000ULL));
    p[1210] = mode_byte;
    p[1211] = cfg.version >= 5 ? kC16V5Model : kC16V4Model;
  }
  return size;
}

std::size_t encode_difop(std::uint8_t version, std::uint16_t rpm,
                         std::span<const float> elevation_deg, std::span<std::uint8_t> out) {
  if (out.size() < kPacketSize || elevation_deg.size() != kChannels) return 0;
  std::uint8_t* p = out.data();
  std::memset(p, 0, kPacketSize);
  std::memcpy(p, kDifopHeader, 4);
  p[8] = static_cast<std::uint8_t>(rpm >> 8);
  p[9] = static_cast<std::uint8_t>(rpm);
  const std::size_t angles_at = version >= 4 ? 234 : 245;
  for (std::size_t i = 0; i < kChannels; ++i) {
    const auto v = static_cast<std::int16_t>(std::lround(elevation_deg[i] * 100.0F));
    const auto u = static_cast<std::uint16_t>(v);
    p[angles_at + 2 * i] = static_cast<std::uint8_t>(u >> 8);
    p[angles_at + 2 * i + 1] = static_cast<std::uint8_t>(u);
  }
  const std::uint8_t utc[6] = {26, 1, 1, 0, 0, 0};
  std::memcpy(p + 52, utc, 6);
  p[kPacketSize - 2] = 0x0F;  // the tail bytes of a DIFOP packet
  p[kPacketSize - 1] = 0xF0;
  return kPacketSize;
}

}  // namespace strider::hal::lidar
