#include "strider/hal/linux/usb.hpp"

#include <libusb.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "strider/core/log.hpp"

namespace strider::hal::linux_backend {

namespace fs = std::filesystem;

namespace {

bool parse_hex16(std::string_view t, std::uint16_t& out) {
  if (t.empty() || t.size() > 4) return false;
  unsigned v = 0;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), v, 16);
  if (r.ec != std::errc() || r.ptr != t.data() + t.size()) return false;
  out = static_cast<std::uint16_t>(v);
  return true;
}

std::string port_path_of(libusb_device* dev) {
  std::uint8_t ports[8];
  const int n = libusb_get_port_numbers(dev, ports, 8);
  if (n <= 0) return {};  // a root hub
  std::string p = std::to_string(libusb_get_bus_number(dev)) + "-";
  for (int i = 0; i < n; ++i) {
    if (i > 0) p += ".";
    p += std::to_string(ports[i]);
  }
  return p;
}

// Every matching device of a libusb device list, with its sysfs attributes and nodes.
void list_devices(const UsbMatch& m, const std::string& sysfs, std::vector<UsbDeviceInfo>& out,
                  std::vector<libusb_device*>* handles, libusb_device** list) {
  for (std::size_t i = 0; list[i] != nullptr; ++i) {
    libusb_device* dev = list[i];
    libusb_device_descriptor d{};
    if (libusb_get_device_descriptor(dev, &d) != 0) continue;
    if (d.idVendor != m.vendor || (!m.any_product && d.idProduct != m.product)) continue;
    UsbDeviceInfo info;
    info.bus = libusb_get_bus_number(dev);
    info.address = libusb_get_device_address(dev);
    info.port_path = port_path_of(dev);
    info.vendor = d.idVendor;
    info.product = d.idProduct;
    info.serial = usb_attribute(sysfs, info.port_path, "serial");
    info.manufacturer = usb_attribute(sysfs, info.port_path, "manufacturer");
    info.product_name = usb_attribute(sysfs, info.port_path, "product");
    if (!m.serial.empty() && info.serial != m.serial) continue;
    info.nodes = usb_nodes(sysfs, info.port_path);
    out.push_back(std::move(info));
    if (handles != nullptr) handles->push_back(dev);
  }
}

std::string usb_error(const char* what, int rc) {
  return std::string(what) + ": " + libusb_error_name(rc);
}

}  // namespace

bool parse_usb_match(std::string_view text, UsbMatch& out) {
  UsbMatch m;
  const std::size_t c1 = text.find(':');
  if (!parse_hex16(text.substr(0, c1), m.vendor)) return false;
  if (c1 == std::string_view::npos) {
    m.any_product = true;
    out = m;
    return true;
  }
  const std::string_view rest = text.substr(c1 + 1);
  const std::size_t c2 = rest.find(':');
  if (!parse_hex16(rest.substr(0, c2), m.product)) return false;
  if (c2 != std::string_view::npos) {
    m.serial = std::string(rest.substr(c2 + 1));
    if (m.serial.empty()) return false;
  }
  out = m;
  return true;
}

std::string usb_attribute(const std::string& sysfs_root, const std::string& port_path,
                          const char* name) {
  if (port_path.empty()) return {};
  std::ifstream f(fs::path(sysfs_root) / "bus/usb/devices" / port_path / name);
  std::string v;
  std::getline(f, v);
  return v;
}

std::vector<std::string> usb_nodes(const std::string& sysfs_root, const std::string& port_path) {
  std::vector<std::string> nodes;
  if (port_path.empty()) return nodes;
  const fs::path dev = fs::path(sysfs_root) / "bus/usb/devices" / port_path;
  std::error_code ec;
  const std::string prefix = port_path + ":";
  for (const fs::directory_entry& e : fs::directory_iterator(dev, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;  // not one of its interfaces
    for (const fs::directory_entry& c : fs::directory_iterator(e.path(), ec)) {
      const std::string cn = c.path().filename().string();
      if (cn == "tty" || cn == "video4linux") {
        for (const fs::directory_entry& n : fs::directory_iterator(c.path(), ec)) {
          nodes.push_back("/dev/" + n.path().filename().string());
        }
      } else if (cn.rfind("ttyUSB", 0) == 0) {
        nodes.push_back("/dev/" + cn);  // usb-serial puts its port under the interface
      }
    }
  }
  std::sort(nodes.begin(), nodes.end());
  return nodes;
}

bool find_usb_devices(const UsbMatch& match, std::vector<UsbDeviceInfo>& out, std::string& error,
                      const std::string& sysfs_root) {
  libusb_context* ctx = nullptr;
  if (const int rc = libusb_init(&ctx); rc != 0) {
    error = usb_error("libusb_init", rc);
    return false;
  }
  libusb_device** list = nullptr;
  const ssize_t n = libusb_get_device_list(ctx, &list);
  if (n < 0) {
    error = usb_error("libusb_get_device_list", static_cast<int>(n));
    libusb_exit(ctx);
    return false;
  }
  list_devices(match, sysfs_root, out, nullptr, list);
  libusb_free_device_list(list, 1);
  libusb_exit(ctx);
  return true;
}

bool reset_usb_device(const UsbMatch& match, std::string& error) {
  UsbBulkConfig cfg;
  cfg.match = match;
  UsbBulkStream s(cfg);
  // Opening claims the interfaces; a reset needs only the handle, but the stream's path
  // finds and opens the device the same way.
  if (!s.open().is_ok()) {
    error = s.error();
    return false;
  }
  const core::Status st = s.reset();
  if (!st.is_ok()) error = s.error();
  s.close();
  return st.is_ok();
}

// ---------------------------------------------------------------------------- uevents

bool parse_uevent(std::span<const std::uint8_t> msg, Uevent& out) {
  out = Uevent{};
  // The header "ACTION@DEVPATH", then NUL-separated KEY=VALUE pairs. libudev's own messages
  // (starting "libudev") are not kernel events.
  std::size_t i = 0;
  bool header = true;
  bool any = false;
  while (i < msg.size()) {
    std::size_t end = i;
    while (end < msg.size() && msg[end] != 0) ++end;
    const std::string_view field(reinterpret_cast<const char*>(msg.data()) + i, end - i);
    i = end + 1;
    if (header) {
      header = false;
      if (field.find('@') == std::string_view::npos) return false;
      continue;
    }
    const std::size_t eq = field.find('=');
    if (eq == std::string_view::npos) continue;
    const std::string_view k = field.substr(0, eq), v = field.substr(eq + 1);
    any = true;
    if (k == "ACTION")
      out.action = v;
    else if (k == "SUBSYSTEM")
      out.subsystem = v;
    else if (k == "DEVTYPE")
      out.devtype = v;
    else if (k == "PRODUCT")
      out.product = v;
    else if (k == "DEVNAME")
      out.devname = v;
    else if (k == "DEVPATH")
      out.devpath = v;
  }
  return any && !out.action.empty();
}

bool uevent_matches(const Uevent& e, const UsbMatch& m) {
  if (e.subsystem != "usb" || e.devtype != "usb_device") return false;
  const std::size_t s1 = e.product.find('/');
  if (s1 == std::string_view::npos) return false;
  const std::size_t s2 = e.product.find('/', s1 + 1);
  std::uint16_t vid = 0, pid = 0;
  if (!parse_hex16(e.product.substr(0, s1), vid) ||
      !parse_hex16(e.product.substr(
                       s1 + 1, s2 == std::string_view::npos ? std::string_view::npos : s2 - s1 - 1),
                   pid)) {
    return false;
  }
  return vid == m.vendor && (m.any_product || pid == m.product);
}

UsbHotplug::~UsbHotplug() {
  if (fd_ >= 0) ::close(fd_);
}

core::Status UsbHotplug::open() {
  fd_ = ::socket(AF_NETLINK, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, NETLINK_KOBJECT_UEVENT);
  if (fd_ < 0) {
    error_ = std::string("uevent socket: ") + core::errno_string(errno);
    return {core::StatusCode::kUnavailable, "uevent socket"};
  }
  sockaddr_nl a{};
  a.nl_family = AF_NETLINK;
  a.nl_groups = 1;  // the kernel's broadcast group
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    error_ = std::string("uevent bind: ") + core::errno_string(errno);
    ::close(fd_);
    fd_ = -1;
    return {core::StatusCode::kUnavailable, "uevent bind"};
  }
  return core::Status::ok();
}

std::size_t UsbHotplug::poll() {
  std::size_t events = 0;
  while (fd_ >= 0) {
    const ssize_t n = ::recv(fd_, buf_.data(), buf_.size(), 0);
    if (n <= 0) break;
    Uevent e;
    if (!parse_uevent({buf_.data(), static_cast<std::size_t>(n)}, e)) {
      ++malformed_;
      continue;
    }
    if (!uevent_matches(e, match_)) continue;
    if (e.action == "add") {
      ++arrivals_;
      ++events;
    } else if (e.action == "remove") {
      ++removals_;
      ++events;
    }
  }
  return events;
}

// ---------------------------------------------------------------------------- bulk stream

UsbBulkStream::~UsbBulkStream() {
  close();
}

core::Status UsbBulkStream::fail(const std::string& what) {
  error_ = what;
  ++counters_.open_failures;
  close();
  return {core::StatusCode::kNotConnected, "usb: open failed"};
}

core::Status UsbBulkStream::open() {
  close();
  lost_ = false;
  head_ = tail_ = 0;
  if (const int rc = libusb_init(&ctx_); rc != 0) {
    ctx_ = nullptr;
    return fail(usb_error("libusb_init", rc));
  }
  libusb_device** list = nullptr;
  if (const ssize_t n = libusb_get_device_list(ctx_, &list); n < 0) {
    return fail(usb_error("libusb_get_device_list", static_cast<int>(n)));
  }
  std::vector<UsbDeviceInfo> found;
  std::vector<libusb_device*> devs;
  list_devices(cfg_.match, "/sys", found, &devs, list);
  if (devs.empty()) {
    libusb_free_device_list(list, 1);
    char ids[48];
    std::snprintf(ids, sizeof ids, "%04x:%04x", cfg_.match.vendor, cfg_.match.product);
    return fail(std::string("usb: no device ") + ids +
                (cfg_.match.serial.empty() ? "" : " serial " + cfg_.match.serial));
  }
  libusb_device* dev = devs.front();
  device_ = found.front();
  int rc = libusb_open(dev, &handle_);
  if (rc != 0) {
    handle_ = nullptr;
    libusb_free_device_list(list, 1);
    return fail(usb_error("usb: open", rc));
  }
  // The CDC data interface (class 0x0A) with a bulk IN and OUT endpoint, or any interface with
  // such a pair; the communication interface (class 0x02) for the line state.
  libusb_config_descriptor* cfg = nullptr;
  rc = libusb_get_active_config_descriptor(dev, &cfg);
  libusb_free_device_list(list, 1);
  if (rc != 0) return fail(usb_error("usb: config descriptor", rc));
  int best_score = -1;
  for (std::uint8_t i = 0; i < cfg->bNumInterfaces; ++i) {
    if (cfg->interface[i].num_altsetting < 1) continue;
    const libusb_interface_descriptor& d = cfg->interface[i].altsetting[0];
    if (d.bInterfaceClass == LIBUSB_CLASS_COMM) comm_if_ = d.bInterfaceNumber;
    std::uint8_t in = 0, out = 0;
    for (std::uint8_t e = 0; e < d.bNumEndpoints; ++e) {
      const libusb_endpoint_descriptor& ep = d.endpoint[e];
      if ((ep.bmAttributes & 3) != LIBUSB_TRANSFER_TYPE_BULK) continue;
      if ((ep.bEndpointAddress & LIBUSB_ENDPOINT_IN) != 0) {
        in = ep.bEndpointAddress;
      } else {
        out = ep.bEndpointAddress;
      }
    }
    if (in == 0 || out == 0) continue;
    const int score = d.bInterfaceClass == LIBUSB_CLASS_DATA ? 2 : 1;
    if (score > best_score) {
      best_score = score;
      data_if_ = d.bInterfaceNumber;
      ep_in_ = in;
      ep_out_ = out;
    }
  }
  libusb_free_config_descriptor(cfg);
  if (data_if_ < 0) return fail("usb: the device has no interface with bulk IN and OUT endpoints");
  if (cfg_.reset_on_open) {
    ++counters_.resets;
    rc = libusb_reset_device(handle_);
    if (rc == LIBUSB_ERROR_NOT_FOUND) return fail("usb: the device re-enumerated on reset");
    if (rc != 0) return fail(usb_error("usb: reset", rc));
  }
  (void)libusb_set_auto_detach_kernel_driver(handle_, 1);  // cdc_acm lets go while claimed
  if (comm_if_ >= 0 && comm_if_ != data_if_) {
    if (libusb_claim_interface(handle_, comm_if_) != 0) comm_if_ = -1;
  }
  rc = libusb_claim_interface(handle_, data_if_);
  if (rc != 0) {
    data_if_ = -1;
    return fail(usb_error("usb: claim the data interface", rc));
  }
  if (comm_if_ >= 0) {
    // DTR and RTS up, and a line coding, as cdc_acm does on open (some bridges need them).
    const std::uint32_t b = cfg_.baud;
    std::uint8_t coding[7] = {static_cast<std::uint8_t>(b),
                              static_cast<std::uint8_t>(b >> 8),
                              static_cast<std::uint8_t>(b >> 16),
                              static_cast<std::uint8_t>(b >> 24),
                              0,
                              0,
                              8};
    (void)libusb_control_transfer(handle_, 0x21, 0x20, 0, static_cast<std::uint16_t>(comm_if_),
                                  coding, sizeof coding, 200);
    (void)libusb_control_transfer(handle_, 0x21, 0x22, 0x03, static_cast<std::uint16_t>(comm_if_),
                                  nullptr, 0, 200);
  }
  for (std::size_t i = 0; i < kTransfers; ++i) {
    xfer_[i] = libusb_alloc_transfer(0);
    if (xfer_[i] == nullptr) return fail("usb: no transfer");
    libusb_fill_bulk_transfer(xfer_[i], handle_, ep_in_, xfer_buf_[i], kTransferBytes,
                              &UsbBulkStream::on_transfer, this, 0);
    rc = libusb_submit_transfer(xfer_[i]);
    if (rc != 0) return fail(usb_error("usb: submit", rc));
    ++in_flight_;
  }
  ++counters_.opens;
  error_.clear();
  return core::Status::ok();
}

void UsbBulkStream::on_transfer(libusb_transfer* t) {
  auto* self = static_cast<UsbBulkStream*>(t->user_data);
  if (t->status == LIBUSB_TRANSFER_COMPLETED) {
    ++self->counters_.transfers;
    for (int i = 0; i < t->actual_length; ++i) {
      if (self->tail_ - self->head_ >= self->ring_.size()) {
        ++self->counters_.overflow_bytes;  // the reader fell behind: the newest bytes are lost
        continue;
      }
      self->ring_[self->tail_++ % self->ring_.size()] = t->buffer[i];
    }
    if (!self->lost_ && !self->closing_ && libusb_submit_transfer(t) == 0) return;
  } else if (t->status != LIBUSB_TRANSFER_CANCELLED) {
    ++self->counters_.transfer_errors;
    self->lost_ = true;  // NO_DEVICE, ERROR, STALL, OVERFLOW: the link is gone
  }
  --self->in_flight_;
}

void UsbBulkStream::close() {
  closing_ = true;
  if (ctx_ != nullptr) {
    for (libusb_transfer* t : xfer_) {
      if (t != nullptr) (void)libusb_cancel_transfer(t);
    }
    // The transfers must come back (cancelled, or failed with the device) before they are
    // freed; a slow machine can take a while after a disconnect.
    for (int i = 0; i < 500 && in_flight_ > 0; ++i) {
      timeval tv{0, 10000};
      (void)libusb_handle_events_timeout_completed(ctx_, &tv, nullptr);
    }
  }
  if (in_flight_ > 0) {
    // Still in flight after 5 s: freeing them (or the context) would let libusb write into
    // freed memory. They are abandoned with their context, counted, and a new one is made.
    ++counters_.abandoned;
    for (libusb_transfer*& t : xfer_) t = nullptr;
    in_flight_ = 0;
    handle_ = nullptr;
    ctx_ = nullptr;
    data_if_ = comm_if_ = -1;
    closing_ = false;
    return;
  }
  for (libusb_transfer*& t : xfer_) {
    if (t != nullptr) libusb_free_transfer(t);
    t = nullptr;
  }
  in_flight_ = 0;
  if (handle_ != nullptr) {
    if (data_if_ >= 0) (void)libusb_release_interface(handle_, data_if_);
    if (comm_if_ >= 0 && comm_if_ != data_if_) (void)libusb_release_interface(handle_, comm_if_);
    libusb_close(handle_);
    handle_ = nullptr;
  }
  data_if_ = comm_if_ = -1;
  if (ctx_ != nullptr) libusb_exit(ctx_);
  ctx_ = nullptr;
  closing_ = false;
}

core::Status UsbBulkStream::read(std::span<std::uint8_t> buf, std::size_t& n) {
  n = 0;
  if (handle_ == nullptr) return {core::StatusCode::kNotConnected, "usb: closed"};
  timeval zero{0, 0};
  (void)libusb_handle_events_timeout_completed(ctx_, &zero, nullptr);
  while (n < buf.size() && head_ < tail_) buf[n++] = ring_[head_++ % ring_.size()];
  if (n == 0 && lost_) {
    ++counters_.disconnects;
    error_ = "usb: the device is gone";
    close();
    return {core::StatusCode::kNotConnected, "usb: device lost"};
  }
  return core::Status::ok();
}

core::Status UsbBulkStream::write(std::span<const std::uint8_t> bytes) {
  if (handle_ == nullptr) return {core::StatusCode::kNotConnected, "usb: closed"};
  int done = 0;
  const int rc = libusb_bulk_transfer(handle_, ep_out_, const_cast<std::uint8_t*>(bytes.data()),
                                      static_cast<int>(bytes.size()), &done, 200);
  if (rc != 0 || done != static_cast<int>(bytes.size())) {
    ++counters_.transfer_errors;
    error_ = usb_error("usb: write", rc);
    if (rc == LIBUSB_ERROR_NO_DEVICE || rc == LIBUSB_ERROR_IO || rc == LIBUSB_ERROR_PIPE) {
      lost_ = true;
    }
    return {core::StatusCode::kIoError, "usb: write failed"};
  }
  return core::Status::ok();
}

void UsbBulkStream::flush() {
  if (handle_ != nullptr) {
    timeval zero{0, 0};
    (void)libusb_handle_events_timeout_completed(ctx_, &zero, nullptr);
  }
  head_ = tail_;
}

core::Status UsbBulkStream::reset() {
  if (handle_ == nullptr) return {core::StatusCode::kNotConnected, "usb: closed"};
  ++counters_.resets;
  const int rc = libusb_reset_device(handle_);
  if (rc == 0) return core::Status::ok();
  error_ = usb_error("usb: reset", rc);
  lost_ = true;  // re-enumerated (NOT_FOUND) or failed: reopen from scratch
  return {core::StatusCode::kIoError, "usb: reset"};
}

}  // namespace strider::hal::linux_backend
