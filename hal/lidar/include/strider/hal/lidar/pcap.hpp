#pragma once
// Classic pcap captures of lidar traffic: a reader that yields the UDP datagrams of a capture
// (link types Ethernet, Linux cooked v1 / v2, BSD loopback and raw IPv4; VLAN tags; microsecond
// or nanosecond files, either byte order) and a writer of Ethernet / IPv4 / UDP records, which
// the wire-level simulation uses to leave captures a user can replay or open in Wireshark.
// Tooling, not the hot path: the reader owns one record buffer, allocated once.
#include <cstdint>
#include <cstdio>
#include <span>
#include <string>
#include <vector>

namespace strider::hal::lidar {

struct Datagram {
  std::int64_t stamp_ns = 0;             // capture time
  std::uint32_t src_ip = 0, dst_ip = 0;  // host byte order
  std::uint16_t src_port = 0, dst_port = 0;
  std::span<const std::uint8_t> payload;
};

struct PcapCounters {
  std::uint64_t records = 0;
  std::uint64_t udp = 0;
  std::uint64_t not_udp = 0;    // other link content, other IP protocols, IPv6
  std::uint64_t fragments = 0;  // IPv4 fragments (lidar packets never need them)
  std::uint64_t truncated = 0;  // captured shorter than the packet
};

class PcapReader {
 public:
  PcapReader() = default;
  ~PcapReader();
  PcapReader(const PcapReader&) = delete;
  PcapReader& operator=(const PcapReader&) = delete;
  // False with `error` set when the file cannot be read or is not a pcap file.
  [[nodiscard]] bool open(const std::string& path, std::string& error);
  // The next UDP datagram; false at the end. A corrupt record header ends the file with `error`.
  [[nodiscard]] bool next(Datagram& out);
  [[nodiscard]] const std::string& error() const { return error_; }
  [[nodiscard]] const PcapCounters& counters() const { return counters_; }

 private:
  [[nodiscard]] bool read_record(std::int64_t& stamp_ns, std::size_t& length, std::size_t& wire);
  std::FILE* file_ = nullptr;
  bool swapped_ = false;
  bool nanos_ = false;
  std::uint32_t link_ = 0;
  std::vector<std::uint8_t> buf_;
  std::string error_;
  PcapCounters counters_;
};

class PcapWriter {
 public:
  PcapWriter() = default;
  ~PcapWriter();
  PcapWriter(const PcapWriter&) = delete;
  PcapWriter& operator=(const PcapWriter&) = delete;
  [[nodiscard]] bool open(const std::string& path, std::string& error);
  // One Ethernet / IPv4 / UDP record (nanosecond file).
  [[nodiscard]] bool write(const Datagram& d);
  void close();

 private:
  std::FILE* file_ = nullptr;
  std::uint16_t ip_id_ = 0;
  std::vector<std::uint8_t> buf_;
};

// "a.b.c.d" into host byte order; false on anything else.
[[nodiscard]] bool parse_ipv4(const std::string& text, std::uint32_t& out);

}  // namespace strider::hal::lidar
