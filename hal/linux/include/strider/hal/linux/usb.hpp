#pragma once
// USB devices through libusb and the kernel's own interfaces, for sensors whose node is not
// enough: find a configured device by vendor / product id and serial, map it to its /dev nodes
// (tty, video), watch it come and go (kernel uevents, so no udev daemon is needed), reset it
// when wedged, and talk to a CDC data interface's bulk endpoints directly (a Hokuyo on a host
// without cdc_acm, or whose tty is stuck).
#include <linux/netlink.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "strider/hal/byte_stream.hpp"

struct libusb_context;
struct libusb_device_handle;
struct libusb_transfer;

namespace strider::hal::linux_backend {

struct UsbMatch {
  std::uint16_t vendor = 0;
  std::uint16_t product = 0;  // 0 with any_product: every product of the vendor
  bool any_product = false;
  std::string serial;  // empty: any
};
// "15d1:0000" or "15d1:0000:H1234567" (hex ids; "15d1" alone matches the vendor's products).
[[nodiscard]] bool parse_usb_match(std::string_view text, UsbMatch& out);

struct UsbDeviceInfo {
  std::uint8_t bus = 0, address = 0;
  std::string port_path;  // sysfs name, "1-1.2"
  std::uint16_t vendor = 0, product = 0;
  std::string serial, manufacturer, product_name;
  std::vector<std::string> nodes;  // "/dev/ttyACM0", "/dev/video2"
};

// The /dev nodes the kernel's drivers created for the device at `port_path` (its interfaces'
// tty, ttyUSB and video4linux children), read from sysfs under `sysfs_root`.
[[nodiscard]] std::vector<std::string> usb_nodes(const std::string& sysfs_root,
                                                 const std::string& port_path);
// A device's sysfs attribute ("serial", "manufacturer"), "" when absent.
[[nodiscard]] std::string usb_attribute(const std::string& sysfs_root, const std::string& port_path,
                                        const char* name);

// The devices that match, found with libusb; false with `error` set when libusb cannot start.
[[nodiscard]] bool find_usb_devices(const UsbMatch& match, std::vector<UsbDeviceInfo>& out,
                                    std::string& error, const std::string& sysfs_root = "/sys");

// Resets the first matching device (a port reset: it re-enumerates, its drivers rebind).
[[nodiscard]] bool reset_usb_device(const UsbMatch& match, std::string& error);

// A kernel uevent (NETLINK_KOBJECT_UEVENT): "add@/devices/...\0ACTION=add\0SUBSYSTEM=usb\0...".
// The fields view the message, which must outlive them.
struct Uevent {
  std::string_view action, subsystem, devtype, product, devname, devpath;
};
[[nodiscard]] bool parse_uevent(std::span<const std::uint8_t> msg, Uevent& out);
// PRODUCT=15d1/0/100 against a match (the kernel writes the ids in hex without leading zeros).
[[nodiscard]] bool uevent_matches(const Uevent& e, const UsbMatch& m);

// Arrivals and removals of matching USB devices, from the kernel's uevent socket; poll() never
// blocks and does not allocate.
class UsbHotplug {
 public:
  explicit UsbHotplug(UsbMatch match) : match_(std::move(match)) {}
  ~UsbHotplug();
  UsbHotplug(const UsbHotplug&) = delete;
  UsbHotplug& operator=(const UsbHotplug&) = delete;
  [[nodiscard]] core::Status open();
  // Reads what has arrived; returns how many matching add / remove events came.
  std::size_t poll();
  [[nodiscard]] std::uint64_t arrivals() const { return arrivals_; }
  [[nodiscard]] std::uint64_t removals() const { return removals_; }
  [[nodiscard]] std::uint64_t malformed() const { return malformed_; }
  [[nodiscard]] const std::string& error() const { return error_; }
  [[nodiscard]] int fd() const { return fd_; }

 private:
  UsbMatch match_;
  int fd_ = -1;
  std::uint64_t arrivals_ = 0, removals_ = 0, malformed_ = 0;
  std::array<std::uint8_t, 8192> buf_{};
  std::string error_;
};

struct UsbBulkConfig {
  UsbMatch match;
  bool reset_on_open = false;   // a port reset before claiming (a wedged sensor)
  std::uint32_t baud = 115200;  // sent as CDC line coding; a Hokuyo ignores it
};

struct UsbBulkCounters {
  std::uint64_t opens = 0, open_failures = 0, resets = 0;
  std::uint64_t transfers = 0, transfer_errors = 0, overflow_bytes = 0, disconnects = 0;
  std::uint64_t abandoned = 0;  // closes whose transfers never came back (left allocated)
};

// A ByteStream over a CDC data interface's bulk IN / OUT endpoints: the kernel driver is
// detached while claimed and reattached on close. Reads are asynchronous transfers kept in
// flight into a fixed ring, so read() never blocks; a vanished device reads kNotConnected.
class UsbBulkStream final : public ByteStream {
 public:
  explicit UsbBulkStream(UsbBulkConfig cfg) : cfg_(std::move(cfg)) {}
  ~UsbBulkStream() override;
  UsbBulkStream(const UsbBulkStream&) = delete;
  UsbBulkStream& operator=(const UsbBulkStream&) = delete;
  [[nodiscard]] core::Status open() override;
  void close() override;
  [[nodiscard]] bool is_open() const override { return handle_ != nullptr; }
  [[nodiscard]] core::Status read(std::span<std::uint8_t> buf, std::size_t& n) override;
  [[nodiscard]] core::Status write(std::span<const std::uint8_t> bytes) override;
  void flush() override;
  // A port reset of the open device (it re-enumerates: the stream reopens on the next read).
  [[nodiscard]] core::Status reset();
  [[nodiscard]] const UsbBulkCounters& counters() const { return counters_; }
  [[nodiscard]] const std::string& error() const { return error_; }
  [[nodiscard]] const UsbDeviceInfo& device() const { return device_; }

 private:
  static void on_transfer(libusb_transfer* t);
  core::Status fail(const std::string& what);
  UsbBulkConfig cfg_;
  libusb_context* ctx_ = nullptr;
  libusb_device_handle* handle_ = nullptr;
  int data_if_ = -1, comm_if_ = -1;
  std::uint8_t ep_in_ = 0, ep_out_ = 0;
  static constexpr std::size_t kTransfers = 2;
  static constexpr std::size_t kTransferBytes = 4096;
  libusb_transfer* xfer_[kTransfers] = {};
  std::uint8_t xfer_buf_[kTransfers][kTransferBytes] = {};
  int in_flight_ = 0;
  bool lost_ = false;
  bool closing_ = false;  // no resubmission while cancelling
  std::array<std::uint8_t, 65536> ring_{};
  std::size_t head_ = 0, tail_ = 0;  // tail - head bytes waiting
  UsbDeviceInfo device_;
  UsbBulkCounters counters_;
  std::string error_;
};

}  // namespace strider::hal::linux_backend
