#include "strider/hal/lidar/pcap.hpp"
#include "strider/core/log.hpp"

#include <cerrno>
#include <cstring>

namespace strider::hal::lidar {
namespace {

// Thread-safe error text.
constexpr std::uint32_t kMagicUs = 0xA1B2C3D4;
constexpr std::uint32_t kMagicNs = 0xA1B23C4D;
constexpr std::uint32_t kLinkNull = 0;
constexpr std::uint32_t kLinkEthernet = 1;
constexpr std::uint32_t kLinkRaw = 101;
constexpr std::uint32_t kLinkSll = 113;
constexpr std::uint32_t kLinkSll2 = 276;
constexpr std::size_t kMaxRecord = 262144;

std::uint32_t swap32(std::uint32_t v) {
  return (v >> 24) | ((v >> 8) & 0xFF00) | ((v << 8) & 0xFF0000) | (v << 24);
}
std::uint16_t be16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] << 8 | p[1]);
}
std::uint32_t be32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) << 24 | static_cast<std::uint32_t>(p[1]) << 16 |
         static_cast<std::uint32_t>(p[2]) << 8 | p[3];
}
void put_be16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v >> 8);
  p[1] = static_cast<std::uint8_t>(v);
}
void put_be32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (24 - 8 * i));
}
template <class T>
bool write_all(std::FILE* f, const T* data, std::size_t n) {
  return std::fwrite(data, 1, n, f) == n;
}

}  // namespace

PcapReader::~PcapReader() {
  if (file_ != nullptr) std::fclose(file_);
}

bool PcapReader::open(const std::string& path, std::string& error) {
  file_ = std::fopen(path.c_str(), "rb");
  if (file_ == nullptr) {
    error = path + ": cannot be opened: " + core::errno_string(errno);
    return false;
  }
  std::uint8_t h[24];
  if (std::fread(h, 1, sizeof h, file_) != sizeof h) {
    error = path + ": too short for a pcap file header";
    return false;
  }
  std::uint32_t magic;
  std::memcpy(&magic, h, 4);
  if (magic == kMagicUs || magic == kMagicNs) {
    swapped_ = false;
  } else if (swap32(magic) == kMagicUs || swap32(magic) == kMagicNs) {
    swapped_ = true;
    magic = swap32(magic);
  } else {
    error = path + ": not a pcap capture (pcapng is not read: save it as pcap)";
    return false;
  }
  nanos_ = magic == kMagicNs;
  std::memcpy(&link_, h + 20, 4);
  if (swapped_) link_ = swap32(link_);
  link_ &= 0xFFFF;
  if (link_ != kLinkNull && link_ != kLinkEthernet && link_ != kLinkRaw && link_ != kLinkSll &&
      link_ != kLinkSll2) {
    error = path + ": link type " + std::to_string(link_) +
            " not supported (Ethernet, Linux cooked, loopback or raw IP)";
    return false;
  }
  buf_.resize(kMaxRecord);
  return true;
}

bool PcapReader::read_record(std::int64_t& stamp_ns, std::size_t& length, std::size_t& wire) {
  std::uint32_t h[4];
  const std::size_t got = std::fread(h, 1, sizeof h, file_);
  if (got == 0) return false;
  if (got != sizeof h) {
    error_ = "truncated record header at the end of the capture";
    return false;
  }
  if (swapped_) {
    for (std::uint32_t& v : h) v = swap32(v);
  }
  if (h[2] > kMaxRecord) {
    error_ = "record of " + std::to_string(h[2]) + " bytes: a corrupt capture";
    return false;
  }
  if (std::fread(buf_.data(), 1, h[2], file_) != h[2]) {
    error_ = "truncated record at the end of the capture";
    return false;
  }
  stamp_ns = static_cast<std::int64_t>(h[0]) * 1'000'000'000LL +
             static_cast<std::int64_t>(h[1]) * (nanos_ ? 1 : 1000);
  length = h[2];
  wire = h[3];
  return true;
}

bool PcapReader::next(Datagram& out) {
  std::int64_t stamp = 0;
  std::size_t len = 0, wire = 0;
  while (read_record(stamp, len, wire)) {
    ++counters_.records;
    const std::uint8_t* p = buf_.data();
    std::size_t off = 0;
    std::uint16_t ethertype = 0x0800;
    if (link_ == kLinkEthernet) {
      if (len < 14) continue;
      ethertype = be16(p + 12);
      off = 14;
      while ((ethertype == 0x8100 || ethertype == 0x88A8) && len >= off + 4) {  // VLAN tags
        ethertype = be16(p + off + 2);
        off += 4;
      }
    } else if (link_ == kLinkSll) {
      if (len < 16) continue;
      ethertype = be16(p + 14);
      off = 16;
    } else if (link_ == kLinkSll2) {
      if (len < 20) continue;
      ethertype = be16(p);
      off = 20;
    } else if (link_ == kLinkNull) {
      if (len < 4) continue;
      std::uint32_t family;
      std::memcpy(&family, p, 4);
      ethertype = (family == 2 || swap32(family) == 2) ? 0x0800 : 0;
      off = 4;
    }
    if (ethertype != 0x0800 || len < off + 20 || (p[off] >> 4) != 4) {
      ++counters_.not_udp;
      continue;
    }
    const std::uint8_t* ip = p + off;
    const std::size_t ihl = static_cast<std::size_t>(ip[0] & 0x0F) * 4;
    const std::size_t total = be16(ip + 2);
    if (ihl < 20 || ip[9] != 17) {
      ++counters_.not_udp;
      continue;
    }
    if ((be16(ip + 6) & 0x3FFF) != 0) {  // more fragments, or an offset
      ++counters_.fragments;
      continue;
    }
    if (len < off + ihl + 8 || total < ihl + 8 || len < off + total || wire > len) {
      ++counters_.truncated;
      continue;
    }
    const std::uint8_t* udp = ip + ihl;
    const std::size_t udp_len = be16(udp + 4);
    if (udp_len < 8 || udp_len > total - ihl) {
      ++counters_.truncated;
      continue;
    }
    out.stamp_ns = stamp;
    out.src_ip = be32(ip + 12);
    out.dst_ip = be32(ip + 16);
    out.src_port = be16(udp);
    out.dst_port = be16(udp + 2);
    out.payload = {udp + 8, udp_len - 8};
    ++counters_.udp;
    return true;
  }
  return false;
}

PcapWriter::~PcapWriter() {
  close();
}

bool PcapWriter::open(const std::string& path, std::string& error) {
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) {
    error = path + ": cannot be written: " + core::errno_string(errno);
    return false;
  }
  std::uint32_t h[6] = {kMagicNs, 0x00040002, 0, 0, 65535, kLinkEthernet};  // version 2.4
  buf_.resize(14 + 20 + 8 + 65535);
  return write_all(file_, reinterpret_cast<const std::uint8_t*>(h), sizeof h);
}

bool PcapWriter::write(const Datagram& d) {
  if (file_ == nullptr || d.payload.size() > 65535 - 28) return false;
  std::uint8_t* p = buf_.data();
  std::memset(p, 0, 42);
  p[0] = 0x02;  // locally administered MAC addresses
  p[6] = 0x02;
  p[11] = 1;
  put_be16(p + 12, 0x0800);
  std::uint8_t* ip = p + 14;
  const auto total = static_cast<std::uint16_t>(20 + 8 + d.payload.size());
  ip[0] = 0x45;
  put_be16(ip + 2, total);
  put_be16(ip + 4, ip_id_++);
  put_be16(ip + 6, 0x4000);  // don't fragment
  ip[8] = 64;
  ip[9] = 17;
  put_be32(ip + 12, d.src_ip);
  put_be32(ip + 16, d.dst_ip);
  std::uint32_t sum = 0;
  for (int i = 0; i < 20; i += 2) sum += be16(ip + i);
  while (sum >> 16) sum = (sum & 0xFFFF) + (sum >> 16);
  put_be16(ip + 10, static_cast<std::uint16_t>(~sum));
  std::uint8_t* udp = ip + 20;
  put_be16(udp, d.src_port);
  put_be16(udp + 2, d.dst_port);
  put_be16(udp + 4, static_cast<std::uint16_t>(8 + d.payload.size()));  // checksum 0: none
  std::memcpy(udp + 8, d.payload.data(), d.payload.size());
  const std::uint32_t len = 14U + total;
  const std::uint32_t rec[4] = {static_cast<std::uint32_t>(d.stamp_ns / 1'000'000'000LL),
                                static_cast<std::uint32_t>(d.stamp_ns % 1'000'000'000LL), len, len};
  return write_all(file_, reinterpret_cast<const std::uint8_t*>(rec), sizeof rec) &&
         write_all(file_, p, len);
}

void PcapWriter::close() {
  if (file_ != nullptr) std::fclose(file_);
  file_ = nullptr;
}

bool parse_ipv4(const std::string& text, std::uint32_t& out) {
  unsigned a = 0, b = 0, c = 0, d = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%u.%u.%u.%u%c", &a, &b, &c, &d, &tail) != 4) return false;
  if (a > 255 || b > 255 || c > 255 || d > 255) return false;
  out = a << 24 | b << 16 | c << 8 | d;
  return true;
}

}  // namespace strider::hal::lidar
