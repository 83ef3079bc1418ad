#pragma once
// The wire-level simulation (a sensor's `backend: wire`): Strider's Linux drivers read the
// simulated sensors through real kernel interfaces instead of calling them.
//   laser scanner  SCIP 2.0 over a pty pair: the simulated Hokuyo (SimScipDevice) on the master,
//                  ScipScanner on the slave through the tty transport (SerialPort)
//   spinning lidar VLP-16 / C16 packets over loopback UDP: SimLidarPacketizer sends from its own
//                  socket; UdpSpinningLidar receives with recvmmsg, filtered to that source
//   imu            MAVLink 2 over a pty pair: SimMavlinkDevice and MavlinkImu on SerialPort
// step() moves the bytes: it runs with the plant (every simulated millisecond in lockstep, on
// the plant thread in real time), so the devices live on one thread and the drivers on theirs,
// with the kernel between them. Everything is built at init; step() does not allocate.
#include <cstdint>
#include <optional>
#include <string>

#include "strider/core/arena.hpp"
#include "strider/core/fixed_vector.hpp"
#include "strider/hal/lidar/pcap.hpp"
#include "strider/hal/linux/byte_streams.hpp"
#include "strider/hal/linux/pty.hpp"
#include "strider/hal/linux/udp_lidar.hpp"
#include "strider/hal/mavlink/mavlink_imu.hpp"
#include "strider/hal/scip/scip_scanner.hpp"
#include "strider/hal/sim/sim_scip.hpp"
#include "strider/hal/sim/sim_sensors.hpp"
#include "strider/hal/sim/sim_wire.hpp"

namespace strider::app {

class JsonWriter;

class WireSim {
 public:
  WireSim() = default;
  WireSim(const WireSim&) = delete;
  WireSim& operator=(const WireSim&) = delete;

  [[nodiscard]] hal::LaserScanner* add_scanner(core::Arena& arena, const hal::Clock& clock,
                                               hal::sim::SimLaserScanner& source,
                                               const hal::sim::SimBody& body,
                                               const hal::LaserScannerInfo& info, const char* name,
                                               std::string& error);
  [[nodiscard]] hal::SpinningLidar* add_lidar(core::Arena& arena, const hal::Clock& clock,
                                              hal::sim::SimSpinningLidar& source,
                                              const std::string& model,
                                              std::span<const float> elevation_deg,
                                              float azimuth_step_deg, float range_min,
                                              float range_max, std::string& error);
  [[nodiscard]] hal::Imu* add_imu(core::Arena& arena, const hal::Clock& clock,
                                  hal::sim::SimImu& source, const hal::sim::SimBody& body,
                                  std::string& error);
  // Packets of the first `seconds` go to a pcap file as well (for `strider lidar decode`).
  [[nodiscard]] bool capture_lidar(const std::string& path, double seconds, std::string& error);
  void step(core::TimeNs now);
  [[nodiscard]] bool active() const { return scanner_count_ > 0 || lidar_ || imu_; }
  void write_report(JsonWriter& j) const;

 private:
  class ScanAdapter final : public hal::sim::ScanSource {
   public:
    hal::sim::SimLaserScanner* source = nullptr;
    const hal::sim::SimBody* body = nullptr;
    core::FixedVector<float> ranges, intensities;
    void scan(std::uint64_t index, std::span<std::uint32_t> mm,
              std::span<std::uint32_t> in) override;
  };
  struct Scanner {
    std::string name;
    hal::linux_backend::PtyPair pty;
    ScanAdapter adapter;
    std::optional<hal::sim::SimScipDevice> device;
    std::optional<hal::linux_backend::SerialPort> port;
    std::optional<hal::scip::ScipScanner> driver;
  };
  struct Lidar {
    Lidar();  // out of line: clang needs the member initialisers before optional<Lidar> is
    std::optional<hal::sim::SimLidarPacketizer> packetizer;
    int tx = -1;
    std::uint16_t to_port = 0;
    std::optional<hal::linux_backend::UdpSpinningLidar> driver;
    hal::lidar::PcapWriter capture;
    core::TimeNs capture_until = -1;
    core::TimeNs capture_from = -1;
    std::uint16_t from_port = 0;
    std::uint64_t send_errors = 0;
    ~Lidar();
  };
  struct ImuWire {
    ImuWire();
    hal::linux_backend::PtyPair pty;
    std::optional<hal::sim::SimMavlinkDevice> device;
    std::optional<hal::linux_backend::SerialPort> port;
    std::optional<hal::mavlink::MavlinkImu> driver;
  };
  static constexpr std::size_t kMaxScanners = 2;
  Scanner scanners_[kMaxScanners];
  std::size_t scanner_count_ = 0;
  std::optional<Lidar> lidar_;
  std::optional<ImuWire> imu_;
  std::uint64_t pty_overruns_ = 0;
};

}  // namespace strider::app
