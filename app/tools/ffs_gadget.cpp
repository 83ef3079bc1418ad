#include "ffs_gadget.hpp"

#include <endian.h>
#include <fcntl.h>
#include <linux/usb/ch9.h>
#include <linux/usb/functionfs.h>
#include <pthread.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdint>
#include <mutex>
#include <thread>

#include "strider/core/log.hpp"

namespace strider::app {

namespace {

// FunctionFS descriptors, v2 layout: the header, the counts, then full- and high-speed sets.
struct __attribute__((packed)) EndpointSet {
  usb_interface_descriptor intf;
  usb_endpoint_descriptor_no_audio in;
  usb_endpoint_descriptor_no_audio out;
};
struct __attribute__((packed)) Descriptors {
  usb_functionfs_descs_head_v2 header;
  std::uint32_t fs_count;
  std::uint32_t hs_count;
  EndpointSet fs;
  EndpointSet hs;
};
constexpr char kInterfaceName[] = "SCIP 2.0 data";
struct __attribute__((packed)) Strings {
  usb_functionfs_strings_head header;
  std::uint16_t lang;
  char name[sizeof kInterfaceName];
};

EndpointSet endpoint_set(std::uint16_t max_packet) {
  EndpointSet s{};
  s.intf.bLength = sizeof s.intf;
  s.intf.bDescriptorType = USB_DT_INTERFACE;
  s.intf.bNumEndpoints = 2;
  s.intf.bInterfaceClass = USB_CLASS_VENDOR_SPEC;
  s.intf.iInterface = 1;
  s.in.bLength = sizeof s.in;
  s.in.bDescriptorType = USB_DT_ENDPOINT;
  s.in.bEndpointAddress = 1 | USB_DIR_IN;
  s.in.bmAttributes = USB_ENDPOINT_XFER_BULK;
  s.in.wMaxPacketSize = htole16(max_packet);
  s.out = s.in;
  s.out.bEndpointAddress = 2 | USB_DIR_OUT;
  return s;
}

bool write_all(int fd, const void* data, std::size_t n) {
  return ::write(fd, data, n) == static_cast<ssize_t>(n);
}

void on_wake(int /*signal*/) {}  // interrupts a blocked endpoint read

}  // namespace

int serve_scip_ffs(const std::string& dir, hal::sim::SimScipDevice& dev, const hal::Clock& clock,
                   double seconds, const CliSignals& signals, std::FILE* out, std::FILE* err) {
  const int ep0 = ::open((dir + "/ep0").c_str(), O_RDWR | O_CLOEXEC);
  if (ep0 < 0) {
    std::fprintf(err, "strider sim-sensor: %s/ep0: %s (is functionfs mounted there?)\n",
                 dir.c_str(), core::errno_string(errno).c_str());
    return 1;
  }
  Descriptors d{};
  d.header.magic = htole32(FUNCTIONFS_DESCRIPTORS_MAGIC_V2);
  d.header.length = htole32(sizeof d);
  d.header.flags = htole32(FUNCTIONFS_HAS_FS_DESC | FUNCTIONFS_HAS_HS_DESC);
  d.fs_count = htole32(3);
  d.hs_count = htole32(3);
  d.fs = endpoint_set(64);
  d.hs = endpoint_set(512);
  Strings s{};
  s.header.magic = htole32(FUNCTIONFS_STRINGS_MAGIC);
  s.header.length = htole32(sizeof s);
  s.header.str_count = htole32(1);
  s.header.lang_count = htole32(1);
  s.lang = htole16(0x0409);
  std::copy(std::begin(kInterfaceName), std::end(kInterfaceName), s.name);
  if (!write_all(ep0, &d, sizeof d) || !write_all(ep0, &s, sizeof s)) {
    std::fprintf(err, "strider sim-sensor: %s/ep0 refused the descriptors: %s\n", dir.c_str(),
                 core::errno_string(errno).c_str());
    ::close(ep0);
    return 1;
  }
  const int ep_in = ::open((dir + "/ep1").c_str(), O_RDWR | O_CLOEXEC);
  const int ep_out = ::open((dir + "/ep2").c_str(), O_RDWR | O_CLOEXEC);
  if (ep_in < 0 || ep_out < 0) {
    std::fprintf(err, "strider sim-sensor: %s/ep1, ep2: %s\n", dir.c_str(),
                 core::errno_string(errno).c_str());
    return 1;
  }
  std::fprintf(out, "sim-sensor scip ffs=%s\n", dir.c_str());
  std::fflush(out);

  struct sigaction sa {};
  sa.sa_handler = on_wake;  // no SA_RESTART: a blocked read returns EINTR
  sigemptyset(&sa.sa_mask);
  sigaction(SIGUSR1, &sa, nullptr);

  std::mutex lock;  // the simulated device is shared by the three threads
  std::atomic<bool> stop{false};
  std::atomic<bool> enabled{false};
  std::atomic<std::uint64_t> enables{0}, disables{0}, setups{0}, shutdowns{0};
  std::atomic<int> running{2};
  // ep0: the function's life (bound, enabled by SET_CONFIGURATION, disabled by a reset or
  // an unplug); class or vendor requests are not expected and are stalled.
  std::thread events([&] {
    usb_functionfs_event ev[4];
    while (!stop) {
      const ssize_t n = ::read(ep0, ev, sizeof ev);
      if (n <= 0) {
        if (n < 0 && errno != EINTR) usleep(10000);
        continue;
      }
      for (std::size_t i = 0; i < static_cast<std::size_t>(n) / sizeof ev[0]; ++i) {
        switch (ev[i].type) {
          case FUNCTIONFS_ENABLE:
            ++enables;
            enabled = true;
            break;
          case FUNCTIONFS_DISABLE:
            ++disables;
            enabled = false;
            break;
          case FUNCTIONFS_SETUP:
            ++setups;
            // A stall: the data stage in the wrong direction.
            if ((ev[i].u.setup.bRequestType & USB_DIR_IN) != 0) {
              (void)::read(ep0, nullptr, 0);
            } else {
              (void)::write(ep0, nullptr, 0);
            }
            break;
          default:
            if (ev[i].type == FUNCTIONFS_UNBIND || ev[i].type == FUNCTIONFS_SUSPEND) {
              enabled = false;
            }
            break;
        }
      }
    }
    --running;
  });
  // OUT: the host's commands into the device.
  std::thread reader([&] {
    std::uint8_t buf[4096];
    while (!stop) {
      const ssize_t n = ::read(ep_out, buf, sizeof buf);
      if (n > 0) {
        const std::lock_guard<std::mutex> g(lock);
        dev.receive({buf, static_cast<std::size_t>(n)});
      } else if (n < 0 && errno != EINTR) {
        if (errno == ESHUTDOWN || errno == ECONNRESET) ++shutdowns;
        usleep(10000);  // disabled (a reset, an unplug): until it is enabled again
      }
    }
    --running;
  });

  const core::TimeNs end = clock.now() + core::from_seconds(seconds);
  std::uint8_t buf[8192];
  std::uint64_t written = 0, dropped = 0;
  while (clock.now() < end && !(signals.stop_request != nullptr && *signals.stop_request != 0)) {
    std::size_t n = 0;
    {
      const std::lock_guard<std::mutex> g(lock);
      n = dev.transmit(buf);
    }
    if (n > 0 && enabled) {
      // A write that fills whole packets would leave the host's larger transfer waiting for
      // more; its last byte goes separately, as a short packet.
      const std::size_t first = n % 64 == 0 && n > 1 ? n - 1 : n;
      if (write_all(ep_in, buf, first) && (first == n || write_all(ep_in, buf + first, 1))) {
        written += n;
      } else {
        dropped += n;  // the host is gone: lost, as on a cable
      }
    } else if (n > 0) {
      dropped += n;
    }
    usleep(1000);
  }
  stop = true;
  // Until both have seen it: a signal sent just before a thread blocks again is not enough.
  while (running > 0) {
    pthread_kill(reader.native_handle(), SIGUSR1);
    pthread_kill(events.native_handle(), SIGUSR1);
    usleep(10000);
  }
  reader.join();
  events.join();
  std::fprintf(out,
               "sim-sensor scip ffs enables=%llu disables=%llu setups=%llu endpoint_shutdowns=%llu "
               "bytes_sent=%llu bytes_dropped=%llu\n",
               static_cast<unsigned long long>(enables.load()),
               static_cast<unsigned long long>(disables.load()),
               static_cast<unsigned long long>(setups.load()),
               static_cast<unsigned long long>(shutdowns.load()),
               static_cast<unsigned long long>(written), static_cast<unsigned long long>(dropped));
  ::close(ep_in);
  ::close(ep_out);
  ::close(ep0);
  return 0;
}

}  // namespace strider::app
