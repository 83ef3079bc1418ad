#include "lidar_cli.hpp"

#include <cstdlib>
#include <span>
#include <string>
#include <vector>

#include "strider/hal/lidar/packets.hpp"
#include "strider/hal/lidar/pcap.hpp"

namespace strider::app {

namespace {

constexpr const char* kLidarUsage =
    "usage: strider lidar decode --model vlp16|c16 --pcap FILE [--port N] [--device-port N]\n"
    "                            [--source IP] [--returns all|strongest|last]\n"
    "                            [--range-min M] [--range-max M] [--rpm N]\n"
    "\n"
    "Decodes the data packets of a capture (pcap, e.g. `tcpdump -w FILE udp port 2368`) with the\n"
    "driver's own decoder and prints every return as CSV:\n"
    "  packet,azimuth_deg,elevation_deg,distance_m,intensity,time_s\n"
    "packet counts the decoded packets from 0; azimuth is the sensor's (clockwise from its front,\n"
    "as in the manuals); time_s is the firing time from the first packet's first firing (capture\n"
    "clock plus the model's firing timing). A C16's DIFOP packets in the capture (port 2369)\n"
    "supply its vertical angles. A summary with the rejections by kind goes to stderr.\n"
    "\n"
    "  --port N          data port (default 2368)\n"
    "  --device-port N   C16 DIFOP port (default 2369)\n"
    "  --source IP       only packets from this sensor address\n"
    "  --returns KIND    dual-return streams: both (all, default), strongest or last\n"
    "  --range-min M     closer returns are dropped (default 0.05)\n"
    "  --range-max M     farther returns are dropped (default 200)\n"
    "  --rpm N           nominal rate for a packet without azimuth steps (default 600)\n";

int lidar_usage(std::FILE* err, const std::string& what) {
  std::fprintf(err, "strider lidar: %s (see `strider lidar --help`)\n", what.c_str());
  return 2;
}

bool to_number(const char* v, double lo, double hi, double& out) {
  char* end = nullptr;
  const double d = std::strtod(v, &end);
  if (end == v || *end != '\0' || !(d >= lo && d <= hi)) return false;
  out = d;
  return true;
}

}  // namespace

int cmd_lidar(int argc, const char* const* argv, std::FILE* out, std::FILE* err) {
  if (argc < 1 || std::string(argv[0]) == "--help" || std::string(argv[0]) == "-h") {
    std::fputs(kLidarUsage, argc < 1 ? err : out);
    return argc < 1 ? 2 : 0;
  }
  if (std::string(argv[0]) != "decode")
    return lidar_usage(err, "unknown subcommand '" + std::string(argv[0]) + "'");
  std::string model, pcap, source, returns = "all";
  double port = hal::lidar::kDefaultDataPort, device_port = hal::lidar::kDefaultDevicePort;
  hal::lidar::DecoderConfig cfg;
  cfg.range_min = 0.05F;
  cfg.range_max = 200.0F;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::fputs(kLidarUsage, out);
      return 0;
    }
    const char* v = i + 1 < argc ? argv[i + 1] : nullptr;
    if (v == nullptr) return lidar_usage(err, a + " needs a value");
    ++i;
    double d = 0;
    if (a == "--model") {
      model = v;
    } else if (a == "--pcap") {
      pcap = v;
    } else if (a == "--source") {
      source = v;
    } else if (a == "--returns") {
      returns = v;
    } else if (a == "--port") {
      if (!to_number(v, 1, 65535, port)) return lidar_usage(err, "--port needs 1..65535");
    } else if (a == "--device-port") {
      if (!to_number(v, 1, 65535, device_port))
        return lidar_usage(err, "--device-port needs 1..65535");
    } else if (a == "--range-min") {
      if (!to_number(v, 0, 1000, d))
        return lidar_usage(err, "--range-min needs metres in [0, 1000]");
      cfg.range_min = static_cast<float>(d);
    } else if (a == "--range-max") {
      if (!to_number(v, 0, 1000, d))
        return lidar_usage(err, "--range-max needs metres in [0, 1000]");
      cfg.range_max = static_cast<float>(d);
    } else if (a == "--rpm") {
      if (!to_number(v, 60, 1200, d)) return lidar_usage(err, "--rpm needs 60..1200");
      cfg.rpm = static_cast<float>(d);
    } else {
      return lidar_usage(err, "unknown option '" + a + "'");
    }
  }
  if (model == "vlp16") {
    cfg.model = hal::lidar::Model::kVlp16;
  } else if (model == "c16") {
    cfg.model = hal::lidar::Model::kC16;
  } else {
    return lidar_usage(err, "--model must be vlp16 or c16");
  }
  if (returns == "all") {
    cfg.returns = hal::lidar::ReturnFilter::kAll;
  } else if (returns == "strongest") {
    cfg.returns = hal::lidar::ReturnFilter::kStrongest;
  } else if (returns == "last") {
    cfg.returns = hal::lidar::ReturnFilter::kLast;
  } else {
    return lidar_usage(err, "--returns must be all, strongest or last");
  }
  if (pcap.empty()) return lidar_usage(err, "--pcap FILE is required");
  std::uint32_t source_ip = 0;
  if (!source.empty() && !hal::lidar::parse_ipv4(source, source_ip)) {
    return lidar_usage(err, "--source needs an IPv4 address, not '" + source + "'");
  }
  hal::lidar::PcapReader reader;
  std::string error;
  if (!reader.open(pcap, error)) {
    std::fprintf(err, "strider lidar: %s\n", error.c_str());
    return 1;
  }
  std::fputs("packet,azimuth_deg,elevation_deg,distance_m,intensity,time_s\n", out);
  hal::lidar::RawPoint points[hal::lidar::kPointsPerPacket];
  std::uint64_t packets = 0, returns_out = 0, other = 0, foreign = 0, difop = 0, difop_bad = 0;
  std::uint64_t bad[static_cast<int>(hal::lidar::PacketError::kCount)] = {};
  std::int64_t t0 = 0;
  // Where a DIFOP packet keeps its angles depends on the version, which only the data packets
  // tell (1206 bytes: v3, 1212: v4 / v5): one seen before them waits.
  std::vector<std::uint8_t> pending_difop;
  std::uint8_t version = 0;
  const auto apply_difop = [&](std::span<const std::uint8_t> bytes) {
    hal::lidar::DeviceInfo info;
    if (hal::lidar::decode_difop(bytes, version, info) == hal::lidar::DifopError::kNone) {
      ++difop;
      cfg.elevations_valid = 1;
      for (std::size_t i = 0; i < hal::lidar::kChannels; ++i)
        cfg.elevation_deg[i] = info.elevation_deg[i];
      cfg.rpm = info.rpm;
    } else {
      ++difop_bad;
    }
  };
  hal::lidar::Datagram d;
  while (reader.next(d)) {
    if (source_ip != 0 && d.src_ip != source_ip) {
      ++foreign;
      continue;
    }
    if (cfg.model == hal::lidar::Model::kC16 &&
        d.dst_port == static_cast<std::uint16_t>(device_port)) {
      if (version == 0) {
        pending_difop.assign(d.payload.begin(), d.payload.end());
      } else {
        apply_difop(d.payload);
      }
      continue;
    }
    if (cfg.model == hal::lidar::Model::kC16 && version == 0 &&
        d.dst_port == static_cast<std::uint16_t>(port)) {
      version = d.payload.size() == hal::lidar::kC16V4PacketSize ? 4 : 3;
      if (!pending_difop.empty()) apply_difop(pending_difop);
    }
    if (d.dst_port != static_cast<std::uint16_t>(port)) {
      ++other;
      continue;
    }
    hal::lidar::PacketInfo info;
    std::size_t n = 0;
    const hal::lidar::PacketError e = hal::lidar::decode_packet(d.payload, cfg, info, points, n);
    if (e != hal::lidar::PacketError::kNone) {
      ++bad[static_cast<int>(e)];
      continue;
    }
    // The capture time is the packet's arrival, after its last firing.
    const std::int64_t first_firing =
        d.stamp_ns - hal::lidar::point_offset_ns(cfg.model, hal::lidar::kBlocks, 0, 0);
    if (packets == 0) t0 = first_firing;
    for (std::size_t i = 0; i < n; ++i) {
      const hal::lidar::RawPoint& p = points[i];
      std::fprintf(out, "%llu,%.2f,%.2f,%.4f,%u,%.9f\n", static_cast<unsigned long long>(packets),
                   p.azimuth * 0.01,
                   static_cast<double>(hal::lidar::elevation_deg(cfg, info, p.ring)),
                   static_cast<double>(p.distance), static_cast<unsigned>(p.intensity),
                   static_cast<double>(first_firing - t0 + p.dt_ns) * 1e-9);
    }
    returns_out += n;
    ++packets;
  }
  std::fprintf(err, "lidar decode packets=%llu points=%llu",
               static_cast<unsigned long long>(packets),
               static_cast<unsigned long long>(returns_out));
  for (int k = 1; k < static_cast<int>(hal::lidar::PacketError::kCount); ++k) {
    if (bad[k] > 0) {
      std::fprintf(err, " rejected_%s=%llu",
                   hal::lidar::to_string(static_cast<hal::lidar::PacketError>(k)),
                   static_cast<unsigned long long>(bad[k]));
    }
  }
  std::fprintf(err, " difop=%llu difop_rejected=%llu foreign=%llu other_ports=%llu\n",
               static_cast<unsigned long long>(difop), static_cast<unsigned long long>(difop_bad),
               static_cast<unsigned long long>(foreign), static_cast<unsigned long long>(other));
  if (!reader.error().empty()) {
    std::fprintf(err, "strider lidar: %s: %s\n", pcap.c_str(), reader.error().c_str());
    return 1;
  }
  return 0;
}

}  // namespace strider::app
