#include "strider/hal/mavlink/mavlink.hpp"

#include <algorithm>
#include <cstring>

namespace strider::hal::mavlink {
namespace {

// CRC_EXTRA and lengths from common.xml (the seed each generated library bakes in).
constexpr MessageInfo kMessages[] = {
    {kHeartbeat, 50, 9, 9},    {kScaledImu, 170, 22, 24},   {kRawImu, 144, 26, 29},
    {kAttitude, 39, 28, 28},   {kCommandLong, 152, 33, 33}, {kCommandAck, 143, 3, 10},
    {kHighresImu, 93, 62, 63},
};

template <class T>
T get(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));  // MAVLink is little-endian, as every Strider target is
  return v;
}
template <class T>
void put(std::uint8_t* p, T v) {
  std::memcpy(p, &v, sizeof(T));
}

std::size_t encode(std::span<std::uint8_t> out, const Header& h, std::uint32_t id,
                   std::span<const std::uint8_t> payload, bool v2) {
  const MessageInfo* info = find_message(id);
  if (info == nullptr || payload.size() > kMaxPayload || (!v2 && id > 255)) return 0;
  std::size_t len = payload.size();
  if (v2) {
    while (len > 1 && payload[len - 1] == 0) --len;  // MAVLink 2 trims trailing zeros
  }
  const std::size_t head = v2 ? 10 : 6;
  const std::size_t total = head + len + 2;
  if (out.size() < total) return 0;
  std::uint8_t* p = out.data();
  p[0] = v2 ? kMagicV2 : kMagicV1;
  p[1] = static_cast<std::uint8_t>(len);
  if (v2) {
    p[2] = 0;
    p[3] = 0;
    p[4] = h.sequence;
    p[5] = h.system_id;
    p[6] = h.component_id;
    p[7] = static_cast<std::uint8_t>(id);
    p[8] = static_cast<std::uint8_t>(id >> 8);
    p[9] = static_cast<std::uint8_t>(id >> 16);
  } else {
    p[2] = h.sequence;
    p[3] = h.system_id;
    p[4] = h.component_id;
    p[5] = static_cast<std::uint8_t>(id);
  }
  if (len > 0) std::memcpy(p + head, payload.data(), len);
  std::uint16_t crc = crc_calculate({p + 1, head - 1 + len});
  crc = crc_accumulate(info->crc_extra, crc);
  p[head + len] = static_cast<std::uint8_t>(crc);
  p[head + len + 1] = static_cast<std::uint8_t>(crc >> 8);
  return total;
}

}  // namespace

const MessageInfo* find_message(std::uint32_t id) {
  for (const MessageInfo& m : kMessages) {
    if (m.id == id) return &m;
  }
  return nullptr;
}

std::uint16_t crc_accumulate(std::uint8_t byte, std::uint16_t crc) {
  std::uint8_t tmp = byte ^ static_cast<std::uint8_t>(crc & 0xFF);
  tmp = static_cast<std::uint8_t>(tmp ^ (tmp << 4));
  return static_cast<std::uint16_t>((crc >> 8) ^ (tmp << 8) ^ (tmp << 3) ^ (tmp >> 4));
}

std::uint16_t crc_calculate(std::span<const std::uint8_t> bytes, std::uint16_t crc) {
  for (const std::uint8_t b : bytes) crc = crc_accumulate(b, crc);
  return crc;
}

// ---------------------------------------------------------------------------- parser

bool Parser::push(std::uint8_t byte, Frame& out) {
  if (n_ == 0) {
    if (byte != kMagicV2 && !(byte == kMagicV1 && cfg_.accept_v1)) {
      ++counters_.bytes_discarded;
      return false;
    }
  }
  buf_[n_++] = byte;
  return next(out);
}

bool Parser::next(Frame& out) {
  while (n_ > 0) {
    std::size_t consumed = 0;
    switch (examine(out, consumed)) {
      case Verdict::kNeedMore:
        return false;
      case Verdict::kFrame:
        drop_front(consumed);
        return true;
      case Verdict::kSkip:
        drop_front(consumed);
        break;
      case Verdict::kReject: {
        // Resynchronise from the byte after the false start: a real frame may begin inside it.
        std::size_t i = 1;
        while (i < n_ && buf_[i] != kMagicV2 && !(buf_[i] == kMagicV1 && cfg_.accept_v1)) ++i;
        counters_.bytes_discarded += i;
        drop_front(i);
        break;
      }
    }
  }
  return false;
}

void Parser::drop_front(std::size_t n) {
  n = std::min(n, n_);
  std::memmove(buf_, buf_ + n, n_ - n);
  n_ -= n;
}

Parser::Verdict Parser::examine(Frame& out, std::size_t& consumed) {
  const bool v2 = buf_[0] == kMagicV2;
  const std::size_t head = v2 ? 10 : 6;
  if (n_ < head) return Verdict::kNeedMore;
  const std::size_t len = buf_[1];
  std::uint8_t incompat = 0;
  std::uint32_t id = 0;
  if (v2) {
    incompat = buf_[2];
    if ((incompat & ~kIncompatSigned) != 0) {
      ++counters_.bad_incompat;
      return Verdict::kReject;
    }
    id = static_cast<std::uint32_t>(buf_[7] | buf_[8] << 8 | buf_[9] << 16);
  } else {
    id = buf_[5];
  }
  const MessageInfo* info = find_message(id);
  if (info == nullptr) {
    // Without its CRC_EXTRA the frame cannot be checked, so it is not trusted to be one: only
    // its first byte is dropped, and a real frame inside it is still found.
    ++counters_.unknown_messages;
    return Verdict::kReject;
  }
  const bool is_signed = (incompat & kIncompatSigned) != 0;
  const std::size_t total = head + len + 2 + (is_signed ? kSignatureLength : 0);
  if (n_ < total) return Verdict::kNeedMore;
  std::uint16_t crc = crc_calculate({buf_ + 1, head - 1 + len});
  crc = crc_accumulate(info->crc_extra, crc);
  const std::uint16_t sent =
      static_cast<std::uint16_t>(buf_[head + len] | buf_[head + len + 1] << 8);
  if (crc != sent) {
    ++counters_.crc_errors;
    return Verdict::kReject;
  }
  consumed = total;
  if (is_signed && !cfg_.accept_signed) {
    ++counters_.signed_refused;
    return Verdict::kSkip;
  }
  if (is_signed) ++counters_.signed_accepted;
  out.version = v2 ? 2 : 1;
  out.length = static_cast<std::uint8_t>(len);
  out.incompat = incompat;
  out.compat = v2 ? buf_[3] : 0;
  out.sequence = v2 ? buf_[4] : buf_[2];
  out.system_id = v2 ? buf_[5] : buf_[3];
  out.component_id = v2 ? buf_[6] : buf_[4];
  out.message_id = id;
  out.is_signed = is_signed;
  std::memcpy(out.payload, buf_ + head, len);
  std::memset(out.payload + len, 0, kMaxPayload - len);  // trimmed zeros restored
  ++counters_.frames;
  if (!v2) ++counters_.v1_frames;
  note_sequence(out);
  return Verdict::kFrame;
}

void Parser::note_sequence(const Frame& f) {
  const auto key = static_cast<std::uint16_t>(f.system_id << 8 | f.component_id);
  for (std::size_t i = 0; i < source_count_; ++i) {
    if (sources_[i].key == key) {
      const auto gap = static_cast<std::uint8_t>(f.sequence - sources_[i].last_seq - 1);
      if (gap < 128) counters_.sequence_gaps += gap;  // larger: a duplicate or a restart
      sources_[i].last_seq = f.sequence;
      return;
    }
  }
  if (source_count_ < kSources) sources_[source_count_++] = {key, f.sequence};
}

std::size_t encode_v2(std::span<std::uint8_t> out, const Header& h, std::uint32_t message_id,
                      std::span<const std::uint8_t> payload) {
  return encode(out, h, message_id, payload, true);
}

std::size_t encode_v1(std::span<std::uint8_t> out, const Header& h, std::uint32_t message_id,
                      std::span<const std::uint8_t> payload) {
  return encode(out, h, message_id, payload, false);
}

// ---------------------------------------------------------------------------- messages
// Field order on the wire: base fields sorted by type size (largest first, stable), then the
// extension fields in declaration order.

Heartbeat decode_heartbeat(const Frame& f) {
  const std::uint8_t* p = f.payload;
  Heartbeat m;
  m.custom_mode = get<std::uint32_t>(p);
  m.type = p[4];
  m.autopilot = p[5];
  m.base_mode = p[6];
  m.system_status = p[7];
  m.mavlink_version = p[8];
  return m;
}

std::size_t pack(const Heartbeat& m, std::span<std::uint8_t, kMaxPayload> p) {
  put(p.data(), m.custom_mode);
  p[4] = m.type;
  p[5] = m.autopilot;
  p[6] = m.base_mode;
  p[7] = m.system_status;
  p[8] = m.mavlink_version;
  return 9;
}

RawImu decode_raw_imu(const Frame& f) {
  const std::uint8_t* p = f.payload;
  RawImu m;
  m.time_usec = get<std::uint64_t>(p);
  for (std::size_t i = 0; i < 3; ++i) {
    m.acc[i] = get<std::int16_t>(p + 8 + 2 * i);
    m.gyro[i] = get<std::int16_t>(p + 14 + 2 * i);
    m.mag[i] = get<std::int16_t>(p + 20 + 2 * i);
  }
  m.id = p[26];
  m.temperature = get<std::int16_t>(p + 27);
  return m;
}

std::size_t pack(const RawImu& m, std::span<std::uint8_t, kMaxPayload> p) {
  put(p.data(), m.time_usec);
  for (std::size_t i = 0; i < 3; ++i) {
    put(p.data() + 8 + 2 * i, m.acc[i]);
    put(p.data() + 14 + 2 * i, m.gyro[i]);
    put(p.data() + 20 + 2 * i, m.mag[i]);
  }
  p[26] = m.id;
  put(p.data() + 27, m.temperature);
  return 29;
}

ScaledImu decode_scaled_imu(const Frame& f) {
  const std::uint8_t* p = f.payload;
  ScaledImu m;
  m.time_boot_ms = get<std::uint32_t>(p);
  for (std::size_t i = 0; i < 3; ++i) {
    m.acc[i] = get<std::int16_t>(p + 4 + 2 * i);
    m.gyro[i] = get<std::int16_t>(p + 10 + 2 * i);
    m.mag[i] = get<std::int16_t>(p + 16 + 2 * i);
  }
  m.temperature = get<std::int16_t>(p + 22);
  return m;
}

std::size_t pack(const ScaledImu& m, std::span<std::uint8_t, kMaxPayload> p) {
  put(p.data(), m.time_boot_ms);
  for (std::size_t i = 0; i < 3; ++i) {
    put(p.data() + 4 + 2 * i, m.acc[i]);
    put(p.data() + 10 + 2 * i, m.gyro[i]);
    put(p.data() + 16 + 2 * i, m.mag[i]);
  }
  put(p.data() + 22, m.temperature);
  return 24;
}

HighresImu decode_highres_imu(const Frame& f) {
  const std::uint8_t* p = f.payload;
  HighresImu m;
  m.time_usec = get<std::uint64_t>(p);
  for (std::size_t i = 0; i < 3; ++i) {
    m.acc[i] = get<float>(p + 8 + 4 * i);
    m.gyro[i] = get<float>(p + 20 + 4 * i);
    m.mag[i] = get<float>(p + 32 + 4 * i);
  }
  m.abs_pressure = get<float>(p + 44);
  m.diff_pressure = get<float>(p + 48);
  m.pressure_alt = get<float>(p + 52);
  m.temperature = get<float>(p + 56);
  m.fields_updated = get<std::uint16_t>(p + 60);
  m.id = p[62];
  return m;
}

std::size_t pack(const HighresImu& m, std::span<std::uint8_t, kMaxPayload> p) {
  put(p.data(), m.time_usec);
  for (std::size_t i = 0; i < 3; ++i) {
    put(p.data() + 8 + 4 * i, m.acc[i]);
    put(p.data() + 20 + 4 * i, m.gyro[i]);
    put(p.data() + 32 + 4 * i, m.mag[i]);
  }
  put(p.data() + 44, m.abs_pressure);
  put(p.data() + 48, m.diff_pressure);
  put(p.data() + 52, m.pressure_alt);
  put(p.data() + 56, m.temperature);
  put(p.data() + 60, m.fields_updated);
  p[62] = m.id;
  return 63;
}

Attitude decode_attitude(const Frame& f) {
  const std::uint8_t* p = f.payload;
  Attitude m;
  m.time_boot_ms = get<std::uint32_t>(p);
  m.roll = get<float>(p + 4);
  m.pitch = get<float>(p + 8);
  m.yaw = get<float>(p + 12);
  m.rollspeed = get<float>(p + 16);
  m.pitchspeed = get<float>(p + 20);
  m.yawspeed = get<float>(p + 24);
  return m;
}

std::size_t pack(const Attitude& m, std::span<std::uint8_t, kMaxPayload> p) {
  put(p.data(), m.time_boot_ms);
  put(p.data() + 4, m.roll);
  put(p.data() + 8, m.pitch);
  put(p.data() + 12, m.yaw);
  put(p.data() + 16, m.rollspeed);
  put(p.data() + 20, m.pitchspeed);
  put(p.data() + 24, m.yawspeed);
  return 28;
}

CommandLong decode_command_long(const Frame& f) {
  const std::uint8_t* p = f.payload;
  CommandLong m;
  for (std::size_t i = 0; i < 7; ++i) m.param[i] = get<float>(p + 4 * i);
  m.command = get<std::uint16_t>(p + 28);
  m.target_system = p[30];
  m.target_component = p[31];
  m.confirmation = p[32];
  return m;
}

std::size_t pack(const CommandLong& m, std::span<std::uint8_t, kMaxPayload> p) {
  for (std::size_t i = 0; i < 7; ++i) put(p.data() + 4 * i, m.param[i]);
  put(p.data() + 28, m.command);
  p[30] = m.target_system;
  p[31] = m.target_component;
  p[32] = m.confirmation;
  return 33;
}

CommandAck decode_command_ack(const Frame& f) {
  CommandAck m;
  m.command = get<std::uint16_t>(f.payload);
  m.result = f.payload[2];
  return m;
}

std::size_t pack(const CommandAck& m, std::span<std::uint8_t, kMaxPayload> p) {
  put(p.data(), m.command);
  p[2] = m.result;
  return 3;
}

}  // namespace strider::hal::mavlink
