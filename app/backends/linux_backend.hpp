#pragma once
// The Linux backend: the robot file's real devices. Laser scanners speak SCIP 2.0 over a tty,
// TCP or libusb bulk; the spinning lidar sends UDP; the IMU is a flight controller on MAVLink
// (tty or UDP); the RGB-D camera is a V4L2 node pair; the drives sit on SocketCAN and the
// e-stop and motor enable on libgpiod lines. open() checks what can be checked before the rate
// groups start (a /dev node that does not exist, a CAN interface that is not there, a GPIO
// chip or line that cannot be requested) and names the device and the reason; silence after
// start (a drive without heartbeat, a lidar without packets) is the robot program's bring-up
// check, with describe() saying what each driver last saw.
#include <optional>
#include <string>

#include "backend.hpp"
#include "strider/app/config.hpp"
#include "strider/hal/linux/byte_streams.hpp"
#include "strider/hal/linux/gpiod_lines.hpp"
#include "strider/hal/linux/linux_clock.hpp"
#include "strider/hal/linux/socket_can.hpp"
#include "strider/hal/linux/udp_lidar.hpp"
#include "strider/hal/linux/usb.hpp"
#include "strider/hal/linux/v4l2_rgbd.hpp"
#include "strider/hal/mavlink/mavlink_imu.hpp"
#include "strider/hal/scip/scip_scanner.hpp"
#include "strider/hal/sim/sim_gpio.hpp"

namespace strider::app {

// An RGB-D camera's robot-file keys as the V4L2 pair's configuration (the robot and
// `strider sensor-check rgbd` alike).
[[nodiscard]] hal::linux_backend::V4l2RgbdConfig v4l2_rgbd_config(const RgbdConfig& c);

// The drive side alone (SocketCAN and the two lines): what `strider drive-test` opens too.
class LinuxDriveDevices {
 public:
  // The lines (libgpiod, or simulated with a warning on `warn` for a bench without them).
  [[nodiscard]] bool open_lines(core::Arena& arena, const RobotConfig& rc, hal::Clock& clock,
                                std::FILE* warn, ErrorText& error);
  // The CAN interface, filtered to what `drives` listens to (after the master's init).
  [[nodiscard]] bool open_can(core::Arena& arena, const RobotConfig& rc,
                              const hal::WheelDrives& drives, ErrorText& error);
  hal::linux_backend::SocketCanBus& can() { return can_; }
  [[nodiscard]] const hal::linux_backend::SocketCanBus& can() const { return can_; }
  hal::GpioInput* estop() { return estop_; }
  hal::GpioOutput* motor_enable() { return enable_; }
  [[nodiscard]] bool estop_realtime() const { return estop_gpiod_ && estop_gpiod_->realtime(); }
  // The motor-enable line as the kernel has it: 1 / 0, or -1 when it is not a line.
  [[nodiscard]] int read_back_enable() const;
  void close() { can_.close(); }

 private:
  hal::linux_backend::SocketCanBus can_;
  std::optional<hal::linux_backend::GpiodInput> estop_gpiod_;
  std::optional<hal::sim::SimGpioInput> estop_sim_;
  std::optional<hal::linux_backend::GpiodOutput> enable_gpiod_;
  hal::sim::SimGpioOutput enable_sim_;
  hal::GpioInput* estop_ = nullptr;
  hal::GpioOutput* enable_ = &enable_sim_;
};

class LinuxBackend final : public Backend {
 public:
  LinuxBackend(const MissionConfig& config, std::FILE* warn);
  ~LinuxBackend() override;
  LinuxBackend(const LinuxBackend&) = delete;
  LinuxBackend& operator=(const LinuxBackend&) = delete;

  [[nodiscard]] const char* name() const override { return "linux"; }
  [[nodiscard]] std::size_t object_bytes() const override { return sizeof(*this); }
  [[nodiscard]] bool open(core::Arena& arena, ErrorText& error) override;
  [[nodiscard]] bool connect(const AssemblyTargets& targets, ErrorText& error) override;
  void write_report(JsonWriter& j) const override;
  void describe(const char* device, char* text, std::size_t size) const override;
  void close() override;
  [[nodiscard]] const LinuxDriveDevices& drive_devices() const { return drive_; }

 private:
  struct Link {
    std::optional<hal::linux_backend::SerialPort> serial;
    std::optional<hal::linux_backend::TcpStream> tcp;
    std::optional<hal::linux_backend::UsbBulkStream> usb;
    std::optional<hal::linux_backend::UdpStream> udp;
    hal::ByteStream* stream = nullptr;
    std::string where;  // for messages: the tty, host:port or USB id
  };
  struct Scanner {
    Link link;
    std::optional<hal::scip::ScipScanner> driver;
  };
  [[nodiscard]] bool open_scanner(core::Arena& arena, const ScannerConfig& c, const char* name,
                                  ErrorText& error);
  [[nodiscard]] bool open_lidar(core::Arena& arena, const SpinningLidarConfig& c, ErrorText& error);
  [[nodiscard]] bool open_imu(core::Arena& arena, const ImuConfig& c, ErrorText& error);
  [[nodiscard]] bool open_rgbd(core::Arena& arena, const RgbdConfig& c, ErrorText& error);

  const MissionConfig& config_;
  std::FILE* warn_;
  hal::linux_backend::LinuxClock clock_;
  Scanner scanners_[RobotDevices::kMaxScanners];
  std::optional<hal::linux_backend::UdpSpinningLidar> lidar_;
  Link imu_link_;
  std::optional<hal::mavlink::MavlinkImu> imu_;
  std::optional<hal::linux_backend::V4l2RgbdCamera> rgbd_;
  LinuxDriveDevices drive_;
  core::Arena* arena_ = nullptr;  // open()'s, for the CAN ring taken in connect()
};

}  // namespace strider::app
