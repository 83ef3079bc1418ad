#include "strider/hal/linux/socket_can.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>

#include "strider/hal/linux/thread_priority.hpp"

namespace strider::hal::linux_backend {

namespace {

core::TimeNs clock_ns(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<core::TimeNs>(ts.tv_sec) * core::kNsPerS + ts.tv_nsec;
}

void sleep_ns(core::TimeNs ns) {
  timespec ts{static_cast<time_t>(ns / core::kNsPerS), static_cast<long>(ns % core::kNsPerS)};
  while (nanosleep(&ts, &ts) != 0 && errno == EINTR) {
  }
}

}  // namespace

CanErrorReport decode_error_frame(std::uint32_t id, const std::uint8_t* data) {
  CanErrorReport r;
  r.bus_off = (id & CAN_ERR_BUSOFF) != 0;
  r.restarted = (id & CAN_ERR_RESTARTED) != 0;
  r.lost_arbitration = (id & CAN_ERR_LOSTARB) != 0;
  r.bus_error = (id & (CAN_ERR_PROT | CAN_ERR_BUSERROR)) != 0;
  r.no_ack = (id & CAN_ERR_ACK) != 0;
  if ((id & CAN_ERR_CRTL) != 0) {
    const std::uint8_t c = data[1];
    r.warning = (c & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) != 0;
    r.passive = (c & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0;
    r.active = (c & CAN_ERR_CRTL_ACTIVE) != 0;
    r.controller_overflow = (c & (CAN_ERR_CRTL_RX_OVERFLOW | CAN_ERR_CRTL_TX_OVERFLOW)) != 0;
  }
  if ((id & CAN_ERR_CNT) != 0) {
    r.has_counters = true;
    r.tx_errors = data[6];
    r.rx_errors = data[7];
  }
  return r;
}

CanBusState next_bus_state(CanBusState s, const CanErrorReport& r) {
  if (r.bus_off) return CanBusState::kBusOff;
  if (r.restarted || r.active) return CanBusState::kErrorActive;
  if (s == CanBusState::kBusOff) return s;  // only a restart leaves bus-off
  if (r.passive) return CanBusState::kErrorPassive;
  if (r.warning) return CanBusState::kErrorWarning;
  return s == CanBusState::kDown ? CanBusState::kErrorActive : s;
}

int SocketCanBus::open_socket(const char*& why) const {
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    why = errno == EAFNOSUPPORT || errno == EPROTONOSUPPORT
              ? "this kernel has no SocketCAN (modules can, can-raw)"
              : "socket(PF_CAN) failed";
    return -1;
  }
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, name_, sizeof(ifr.ifr_name));
  if (::ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
    why = "no such CAN interface";
    ::close(fd);
    return -1;
  }
  const int index = ifr.ifr_ifindex;
  if (::ioctl(fd, SIOCGIFFLAGS, &ifr) < 0 || (ifr.ifr_flags & IFF_UP) == 0) {
    why = "CAN interface is down";
    ::close(fd);
    return -1;
  }
  can_filter filters[64];
  for (std::size_t i = 0; i < filter_count_; ++i) {
    filters[i].can_id = filters_[i].id;
    filters[i].can_mask = filters_[i].mask;
  }
  const can_err_mask_t err_mask = CAN_ERR_MASK;
  const int on = 1;
  const bool ok =
      (filter_count_ == 0 ||
       ::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, filters,
                    static_cast<socklen_t>(filter_count_ * sizeof(can_filter))) == 0) &&
      ::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof(err_mask)) == 0 &&
      ::setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof(on)) == 0 &&
      ::setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof(on)) == 0;
  if (!ok) {
    why = "setsockopt on the CAN socket failed";
    ::close(fd);
    return -1;
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = index;
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) < 0) {
    why = "bind to the CAN interface failed";
    ::close(fd);
    return -1;
  }
  return fd;
}

core::Status SocketCanBus::open(core::Arena& arena, const SocketCanConfig& config) {
  if (running_.load()) return {core::StatusCode::kInvalidArgument, "CAN bus already open"};
  const std::size_t len = std::strlen(config.interface_name);
  if (len == 0 || len >= sizeof(name_)) {
    return {core::StatusCode::kInvalidArgument, "CAN interface name empty or too long"};
  }
  if (config.filters.size() > sizeof(filters_) / sizeof(filters_[0])) {
    return {core::StatusCode::kInvalidArgument, "more than 64 CAN receive filters"};
  }
  std::memcpy(name_, config.interface_name, len + 1);
  filter_count_ = config.filters.size();
  for (std::size_t i = 0; i < filter_count_; ++i) filters_[i] = config.filters[i];
  reopen_min_ = config.reopen_min;
  reopen_max_ = config.reopen_max;
  if (rx_.capacity() == 0 && !rx_.init(arena, config.rx_capacity)) {
    return {core::StatusCode::kCapacityExceeded, "arena too small for the CAN receive ring"};
  }
  const char* why = "";
  const int fd = open_socket(why);
  if (fd < 0) return {core::StatusCode::kUnavailable, why};
  fd_.store(fd);
  link_ok_.store(true);
  state_.store(CanBusState::kErrorActive);
  running_.store(true);
  thread_ = std::thread([this] { rx_loop(); });
  realtime_ = set_fifo(thread_, config.rt_priority);
  return core::Status::ok();
}

void SocketCanBus::close() {
  running_.store(false);
  if (thread_.joinable()) thread_.join();
  const int fd = fd_.exchange(-1);
  if (fd >= 0) ::close(fd);
  state_.store(CanBusState::kDown);
}

core::Status SocketCanBus::send(const CanFrame& frame) {
  can_frame f{};
  f.can_id = frame.id & ((frame.flags & CanFrame::kExtended) != 0 ? CAN_EFF_MASK : CAN_SFF_MASK);
  if ((frame.flags & CanFrame::kExtended) != 0) f.can_id |= CAN_EFF_FLAG;
  if ((frame.flags & CanFrame::kRemote) != 0) f.can_id |= CAN_RTR_FLAG;
  f.len = frame.dlc > 8 ? 8 : frame.dlc;
  std::memcpy(f.data, frame.data, 8);
  const int fd = fd_.load(std::memory_order_relaxed);
  if (fd < 0 || !link_ok_.load(std::memory_order_relaxed)) {
    tx_errors_.add();
    return {core::StatusCode::kNotConnected, "CAN interface down"};
  }
  const ssize_t n = ::send(fd, &f, sizeof(f), MSG_DONTWAIT);
  if (n == static_cast<ssize_t>(sizeof(f))) {
    tx_frames_.add();
    return core::Status::ok();
  }
  if (n < 0 && errno == EAGAIN) {
    tx_would_block_.add();
    return {core::StatusCode::kCapacityExceeded, "CAN send buffer full (EAGAIN)"};
  }
  if (n < 0 && errno == ENOBUFS) {
    tx_no_buffers_.add();
    return {core::StatusCode::kCapacityExceeded, "CAN transmit queue full (ENOBUFS)"};
  }
  tx_errors_.add();
  if (n < 0 && (errno == ENETDOWN || errno == ENODEV || errno == ENXIO)) {
    lost_link();
    return {core::StatusCode::kNotConnected, "CAN interface down"};
  }
  return {core::StatusCode::kIoError, "CAN send failed"};
}

core::Status SocketCanBus::receive(CanFrame& frame) {
  return rx_.try_pop(frame) ? core::Status::ok() : core::Status::no_data();
}

void SocketCanBus::lost_link() {
  if (link_ok_.exchange(false)) {
    link_down_.add();
    state_.store(CanBusState::kDown, std::memory_order_relaxed);
  }
}

void SocketCanBus::handle_error_frame(std::uint32_t id, const std::uint8_t* data) {
  error_frames_.add();
  const CanErrorReport r = decode_error_frame(id, data);
  const CanBusState before = state_.load(std::memory_order_relaxed);
  const CanBusState after = next_bus_state(before, r);
  if (r.bus_off && before != CanBusState::kBusOff) bus_off_.add();
  if (r.restarted) restarted_.add();
  if (r.warning && after == CanBusState::kErrorWarning && before != after) error_warning_.add();
  if (r.passive && after == CanBusState::kErrorPassive && before != after) error_passive_.add();
  if (r.lost_arbitration) lost_arbitration_.add();
  if (r.bus_error) bus_errors_.add();
  if (r.no_ack) no_ack_.add();
  if (r.controller_overflow) controller_overflow_.add();
  if (r.has_counters) {
    tec_.store(r.tx_errors, std::memory_order_relaxed);
    rec_.store(r.rx_errors, std::memory_order_relaxed);
  }
  state_.store(after, std::memory_order_relaxed);
}

void SocketCanBus::rx_loop() {
  core::TimeNs backoff = reopen_min_;
  while (running_.load(std::memory_order_relaxed)) {
    const int fd = fd_.load(std::memory_order_relaxed);
    if (!link_ok_.load(std::memory_order_relaxed)) {
      // Reopen by name: a re-created interface has a new index. The new socket takes the old
      // descriptor's number, so concurrent senders never see a closed or foreign descriptor.
      const char* why = "";
      const int fresh = open_socket(why);
      if (fresh >= 0 && ::dup2(fresh, fd) >= 0) {
        ::close(fresh);
        reopens_.add();
        backoff = reopen_min_;
        state_.store(CanBusState::kErrorActive, std::memory_order_relaxed);
        link_ok_.store(true, std::memory_order_relaxed);
      } else {
        if (fresh >= 0) ::close(fresh);
        sleep_ns(backoff);
        backoff = backoff * 2 > reopen_max_ ? reopen_max_ : backoff * 2;
      }
      continue;
    }
    pollfd p{fd, POLLIN, 0};
    const int ready = ::poll(&p, 1, 100);
    if (ready <= 0) continue;
    if ((p.revents & (POLLERR | POLLHUP | POLLNVAL)) != 0 && (p.revents & POLLIN) == 0) {
      int err = 0;
      socklen_t len = sizeof(err);
      ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len);
      if (err == ENETDOWN || err == ENODEV || (p.revents & (POLLHUP | POLLNVAL)) != 0) {
        lost_link();
      }
      continue;
    }
    // Drain what is queued; each frame carries its kernel receive time (CLOCK_REALTIME),
    // moved onto the monotonic clock the rest of Strider runs on.
    for (;;) {
      can_frame f{};
      alignas(
          cmsghdr) char control[CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t))];
      iovec iov{&f, sizeof(f)};
      msghdr msg{};
      msg.msg_iov = &iov;
      msg.msg_iovlen = 1;
      msg.msg_control = control;
      msg.msg_controllen = sizeof(control);
      const ssize_t n = ::recvmsg(fd, &msg, MSG_DONTWAIT);
      if (n < 0) {
        if (errno == ENETDOWN || errno == ENODEV) lost_link();
        break;
      }
      if (n != static_cast<ssize_t>(sizeof(f))) {
        bad_reads_.add();
        continue;
      }
      core::TimeNs stamp = -1;
      for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
        if (c->cmsg_level != SOL_SOCKET) continue;
        if (c->cmsg_type == SO_TIMESTAMPNS) {
          timespec ts{};
          std::memcpy(&ts, CMSG_DATA(c), sizeof(ts));
          const core::TimeNs offset = clock_ns(CLOCK_REALTIME) - clock_ns(CLOCK_MONOTONIC);
          stamp = static_cast<core::TimeNs>(ts.tv_sec) * core::kNsPerS + ts.tv_nsec - offset;
        } else if (c->cmsg_type == SO_RXQ_OVFL) {
          std::uint32_t drops = 0;
          std::memcpy(&drops, CMSG_DATA(c), sizeof(drops));
          if (drops != last_kernel_drops_) kernel_drops_.add(drops - last_kernel_drops_);
          last_kernel_drops_ = drops;
        }
      }
      if (stamp < 0) stamp = clock_ns(CLOCK_MONOTONIC);
      if ((f.can_id & CAN_ERR_FLAG) != 0) {
        handle_error_frame(f.can_id & CAN_ERR_MASK, f.data);
        continue;
      }
      CanFrame out;
      out.flags =
          static_cast<std::uint8_t>(((f.can_id & CAN_EFF_FLAG) != 0 ? CanFrame::kExtended : 0) |
                                    ((f.can_id & CAN_RTR_FLAG) != 0 ? CanFrame::kRemote : 0));
      out.id = f.can_id & ((f.can_id & CAN_EFF_FLAG) != 0 ? CAN_EFF_MASK : CAN_SFF_MASK);
      out.dlc = f.len > 8 ? 8 : f.len;
      std::memcpy(out.data, f.data, 8);
      out.stamp = stamp;
      rx_frames_.add();
      if (state_.load(std::memory_order_relaxed) == CanBusState::kDown) {
        state_.store(CanBusState::kErrorActive, std::memory_order_relaxed);
      }
      if (!rx_.try_push(out)) rx_ring_full_.add();
    }
  }
}

CanErrorCounters SocketCanBus::counters() const {
  CanErrorCounters c;
  c.tx_errors = tec_.load(std::memory_order_relaxed);
  c.rx_errors = rec_.load(std::memory_order_relaxed);
  c.bus_off = bus_off_.get();
  c.tx_dropped = tx_would_block_.get() + tx_no_buffers_.get();
  c.rx_overruns = rx_ring_full_.get() + kernel_drops_.get();
  return c;
}

SocketCanCounters SocketCanBus::detailed() const {
  SocketCanCounters c;
  c.rx_frames = rx_frames_.get();
  c.tx_frames = tx_frames_.get();
  c.tx_would_block = tx_would_block_.get();
  c.tx_no_buffers = tx_no_buffers_.get();
  c.tx_errors = tx_errors_.get();
  c.rx_ring_full = rx_ring_full_.get();
  c.kernel_drops = kernel_drops_.get();
  c.error_frames = error_frames_.get();
  c.bus_off = bus_off_.get();
  c.error_warning = error_warning_.get();
  c.error_passive = error_passive_.get();
  c.restarted = restarted_.get();
  c.lost_arbitration = lost_arbitration_.get();
  c.bus_errors = bus_errors_.get();
  c.no_ack = no_ack_.get();
  c.controller_overflow = controller_overflow_.get();
  c.bad_reads = bad_reads_.get();
  c.link_down = link_down_.get();
  c.reopens = reopens_.get();
  return c;
}

}  // namespace strider::hal::linux_backend
