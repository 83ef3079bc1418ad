#include "control.hpp"

#include <fcntl.h>
#include <grp.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "strider/core/log.hpp"
#include "strider/hal/can_bus.hpp"
#include "strider/hal/wheel_drives.hpp"
#include "strider/nav/safety_chain.hpp"
#include "tasks.hpp"

namespace strider::app {

namespace {

// Appends to a fixed reply buffer; what does not fit is cut (the last line still says why).
struct Reply {
  char* out;
  std::size_t cap, len = 0;
  void add(const char* fmt, ...) __attribute__((format(printf, 2, 3))) {
    if (len + 1 >= cap) return;
    va_list ap;
    va_start(ap, fmt);
    const int n = std::vsnprintf(out + len, cap - len, fmt, ap);
    va_end(ap);
    if (n > 0) len = std::min(cap - 1, len + static_cast<std::size_t>(n));
  }
};

const char* bus_state_name(std::uint8_t s) {
  switch (static_cast<hal::CanBusState>(s)) {
    case hal::CanBusState::kErrorActive:
      return "error-active";
    case hal::CanBusState::kErrorWarning:
      return "error-warning";
    case hal::CanBusState::kErrorPassive:
      return "error-passive";
    case hal::CanBusState::kBusOff:
      return "bus-off";
    case hal::CanBusState::kDown:
      return "down";
  }
  return "?";
}

// Whitespace-separated words of the line, at most `max`.
std::size_t split(char* line, char** words, std::size_t max) {
  std::size_t n = 0;
  char* save = nullptr;
  for (char* w = strtok_r(line, " \t\r\n", &save); w != nullptr && n < max;
       w = strtok_r(nullptr, " \t\r\n", &save)) {
    words[n++] = w;
  }
  return n;
}

bool number(const char* s, double lo, double hi, double& out) {
  char* end = nullptr;
  out = std::strtod(s, &end);
  return end != s && *end == '\0' && std::isfinite(out) && out >= lo && out <= hi;
}

void write_status(const ControlPort& port, Reply& r) {
  r.add("mission %s backend %s\n", port.mission, port.backend);
  const DriveStatus d = port.drive_status->load();
  r.add("safety state=%s cause=%s soft=%s estop=%s enables=%llu refused=%llu\n",
        nav::safety_state_name(static_cast<nav::SafetyState>(d.safety_state)),
        nav::stop_cause_name(static_cast<nav::StopCause>(d.cause)),
        nav::stop_cause_name(static_cast<nav::StopCause>(d.soft_cause)),
        d.estop != 0 ? "pressed" : "released", static_cast<unsigned long long>(d.enables),
        static_cast<unsigned long long>(d.refused));
  r.add("can bus=%s motor_enable=%d\n", bus_state_name(d.bus_state), d.motor_enable);
  for (std::size_t i = 0; i < d.axes && i < DriveStatus::kMaxAxes; ++i) {
    r.add("drive node=%u phase=%s\n", static_cast<unsigned>(d.node[i]),
          hal::axis_phase_name(static_cast<hal::AxisPhase>(d.phase[i])));
  }
  const SensorStatus s = port.sensor_status->load();
  for (std::size_t i = 0; i < s.count && i < SensorStatus::kMax; ++i) {
    if (s.age_s[i] < 0) {
      r.add("sensor %s no data yet\n", s.name[i]);
    } else {
      r.add("sensor %s age_s=%.3f%s\n", s.name[i], s.age_s[i], s.stale[i] != 0 ? " stale" : "");
    }
  }
  r.add("pose x=%.3f y=%.3f yaw=%.3f linear=%.3f angular=%.3f\n", d.x, d.y, d.yaw, d.linear,
        d.angular);
  if (port.goal_status != nullptr) {
    const GoalStatus g = port.goal_status->load();
    r.add("goals total=%u settled=%u refused=%u", g.total, g.settled, g.refused);
    if (g.active != 0) r.add(" active=%u x=%.3f y=%.3f", g.current, g.x, g.y);
    r.add("\n");
  }
}

}  // namespace

std::size_t handle_request(ControlPort& port, const char* line, std::size_t len, char* out,
                           std::size_t cap) {
  Reply r{out, cap};
  port.requests.fetch_add(1, std::memory_order_relaxed);
  char buf[256];
  if (len >= sizeof buf) {
    port.malformed.fetch_add(1, std::memory_order_relaxed);
    r.add("error: request longer than %zu bytes\n", sizeof buf - 1);
    return r.len;
  }
  std::memcpy(buf, line, len);
  buf[len] = '\0';
  for (std::size_t i = 0; i < len; ++i) {
    const auto c = static_cast<unsigned char>(buf[i]);
    if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c >= 0x7f) {
      port.malformed.fetch_add(1, std::memory_order_relaxed);
      r.add("error: request is not a line of text\n");
      return r.len;
    }
  }
  char* w[8];
  const std::size_t n = split(buf, w, std::size(w));
  auto bad = [&](const char* why) {
    port.malformed.fetch_add(1, std::memory_order_relaxed);
    r.add("error: %s (status | enable | stop | goal X Y YAW | cancel | pose X Y YAW)\n", why);
    return r.len;
  };
  if (n == 0) return bad("empty request");
  const std::string_view cmd = w[0];
  if (cmd == "status" && n == 1) {
    write_status(port, r);
  } else if (cmd == "enable" && n == 1) {
    port.drive->request_enable();
    r.add("enable requested (taken once every drive is up and the e-stop released)\n");
  } else if (cmd == "stop" && n == 1) {
    port.drive->request_stop();
    r.add("stop requested (a latched safe stop; `enable` resumes)\n");
  } else if (cmd == "goal" || cmd == "pose") {
    double x = 0, y = 0, yaw = 0;
    if (n != 4) return bad(cmd == "goal" ? "goal needs X Y YAW" : "pose needs X Y YAW");
    if (!number(w[1], -1e4, 1e4, x) || !number(w[2], -1e4, 1e4, y) ||
        !number(w[3], -2 * M_PI, 2 * M_PI, yaw)) {
      return bad(
          cmd == "goal"
              ? "goal needs X and Y in metres (|v| <= 1e4) and YAW in radians (|v| <= 2 pi)"
              : "pose needs X and Y in metres (|v| <= 1e4) and YAW in radians (|v| <= 2 pi)");
    }
    if (cmd == "pose") {
      if (port.pose == nullptr) {
        port.refused.fetch_add(1, std::memory_order_relaxed);
        r.add(
            "error: no prior map: the robot sets its pose only on a map (strider run --map, "
            "mission.map); SLAM maps from where it started\n");
        return r.len;
      }
      if (!port.pose->post(x, y, yaw)) {
        port.refused.fetch_add(1, std::memory_order_relaxed);
        r.add("error: another pose is being set; try again\n");
        return r.len;
      }
      r.add(
          "pose set x=%.3f y=%.3f yaw=%.3f: the next scan is searched for near it and the "
          "robot put where it fits\n",
          x, y, yaw);
      r.add("ok\n");
      return r.len;
    }
    if (port.goal_status == nullptr) {
      port.refused.fetch_add(1, std::memory_order_relaxed);
      r.add("error: this mission follows a route; it takes no goals\n");
      return r.len;
    }
    if (!port.goals.try_push(GoalRequest{x, y, yaw, 0})) {
      port.refused.fetch_add(1, std::memory_order_relaxed);
      r.add("error: too many requests waiting for the planner; try again\n");
      return r.len;
    }
    r.add("goal queued x=%.3f y=%.3f yaw=%.3f\n", x, y, yaw);
  } else if (cmd == "cancel" && n == 1) {
    if (port.goal_status == nullptr || !port.goals.try_push(GoalRequest{0, 0, 0, 1})) {
      port.refused.fetch_add(1, std::memory_order_relaxed);
      r.add("error: cannot cancel now (route mode, or the planner's queue is full)\n");
      return r.len;
    }
    r.add("cancel queued\n");
  } else {
    return bad("unknown request");
  }
  r.add("ok\n");
  return r.len;
}

// ---------------------------------------------------------------------------- server

ControlServer::~ControlServer() {
  stop();
}

bool ControlServer::open(const std::string& path, const std::string& group, ErrorText& error) {
  char ebuf[64];
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (path.empty() || path.size() >= sizeof addr.sun_path) {
    error.set("control socket '%s': expected a path of 1 to %zu characters", path.c_str(),
              sizeof addr.sun_path - 1);
    return false;
  }
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  if (!group.empty()) {
    struct group gr {};
    struct group* g = nullptr;
    char buf[4096];
    if (::getgrnam_r(group.c_str(), &gr, buf, sizeof buf, &g) != 0) g = nullptr;
    if (g == nullptr) {
      error.set("control socket %s: control.group: no group '%s' on this machine", path.c_str(),
                group.c_str());
      return false;
    }
    group_id_ = g->gr_gid;
    has_group_ = true;
  }
  listen_fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (listen_fd_ < 0) {
    error.set("control socket %s: %s", path.c_str(), core::errno_text(errno, ebuf, sizeof ebuf));
    return false;
  }
  // A socket file left by a robot that died is replaced; one another process serves is not.
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0) {
    if (!S_ISSOCK(st.st_mode)) {
      error.set("control socket %s: the path exists and is not a socket", path.c_str());
      return false;
    }
    const int probe = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    const bool live =
        probe >= 0 && ::connect(probe, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0;
    if (probe >= 0) ::close(probe);
    if (live) {
      error.set("control socket %s: another process serves it (a robot already running?)",
                path.c_str());
      return false;
    }
    ::unlink(path.c_str());
  }
  // Owner and group only, from the moment the file exists.
  const mode_t old = ::umask(0117);
  const int b = ::bind(listen_fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
  const int bind_errno = errno;
  ::umask(old);
  if (b != 0) {
    error.set("control socket %s: cannot create it: %s", path.c_str(),
              core::errno_text(bind_errno, ebuf, sizeof ebuf));
    ::close(listen_fd_);
    listen_fd_ = -1;
    return false;
  }
  path_ = path;
  if (has_group_ && ::chown(path.c_str(), static_cast<uid_t>(-1), group_id_) != 0) {
    error.set("control socket %s: cannot give it to group %s: %s", path.c_str(), group.c_str(),
              core::errno_text(errno, ebuf, sizeof ebuf));
    return false;
  }
  if (::listen(listen_fd_, 8) != 0) {
    error.set("control socket %s: listen: %s", path.c_str(),
              core::errno_text(errno, ebuf, sizeof ebuf));
    return false;
  }
  return true;
}

void ControlServer::start(ControlPort& port) {
  port_ = &port;
  run_.store(true);
  thread_ = std::thread([this] { serve(); });
}

void ControlServer::stop() {
  run_.store(false);
  if (thread_.joinable()) thread_.join();
  if (listen_fd_ >= 0) ::close(listen_fd_);
  listen_fd_ = -1;
  if (!path_.empty()) ::unlink(path_.c_str());
  path_.clear();
}

void ControlServer::serve() {
  while (run_.load(std::memory_order_relaxed)) {
    pollfd p{listen_fd_, POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
    if (fd < 0) continue;
    answer(fd);
    ::close(fd);
  }
}

void ControlServer::answer(int fd) {
  char reply[kControlReplyMax];
  // Only the owner, root and (when named) the socket's group: the file mode keeps others
  // out already; the peer's credentials are checked as well (a socket passed on, a mode
  // changed by hand).
  ucred cred{};
  socklen_t len = sizeof cred;
  bool allowed = false;
  if (::getsockopt(fd, SOL_SOCKET, SO_PEERCRED, &cred, &len) == 0) {
    allowed = cred.uid == 0 || cred.uid == ::geteuid() || (has_group_ && cred.gid == group_id_);
  }
  if (!allowed) {
    port_->refused.fetch_add(1, std::memory_order_relaxed);
    const int n = std::snprintf(reply, sizeof reply, "error: not authorised (uid %u)\n",
                                static_cast<unsigned>(cred.uid));
    (void)::send(fd, reply, static_cast<std::size_t>(n), MSG_NOSIGNAL);
    return;
  }
  // One line within a second; a client that sends nothing or too much is answered and dropped.
  char line[512];
  std::size_t got = 0;
  bool have_line = false;
  for (int waited = 0; waited < 10 && got < sizeof line && !have_line; ++waited) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    const ssize_t n = ::recv(fd, line + got, sizeof line - got, MSG_DONTWAIT);
    if (n <= 0) break;
    const std::size_t before = got;
    got += static_cast<std::size_t>(n);
    have_line = std::memchr(line + before, '\n', static_cast<std::size_t>(n)) != nullptr;
  }
  std::size_t n = 0;
  if (got == 0) {
    port_->malformed.fetch_add(1, std::memory_order_relaxed);
    n = static_cast<std::size_t>(
        std::snprintf(reply, sizeof reply, "error: no request within a second\n"));
  } else {
    const char* nl = static_cast<const char*>(std::memchr(line, '\n', got));
    n = handle_request(*port_, line, nl != nullptr ? static_cast<std::size_t>(nl - line) : got,
                       reply, sizeof reply);
  }
  std::size_t sent = 0;
  while (sent < n) {
    pollfd p{fd, POLLOUT, 0};
    if (::poll(&p, 1, 1000) <= 0) break;
    const ssize_t w = ::send(fd, reply + sent, n - sent, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (w <= 0) break;
    sent += static_cast<std::size_t>(w);
  }
}

}  // namespace strider::app
