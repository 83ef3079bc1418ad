#include "ctl.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>
#include <string_view>

#include "strider/core/log.hpp"

namespace strider::app {

namespace {

constexpr const char* kCtlUsage =
    "usage: strider ctl SOCKET status | enable | stop | goal X Y YAW | cancel | pose X Y YAW\n"
    "\n"
    "Talks to a running robot through its control socket (the robot file's control.socket):\n"
    "  status          every device, the safety chain, the pose and the goals\n"
    "  enable          allow motion (taken once every drive is up and the e-stop released)\n"
    "  stop            a latched safe stop: quick stop on every drive until the next enable\n"
    "  goal X Y YAW    queue a goal in the map frame (metres, radians)\n"
    "  cancel          end the goal in progress and every queued one; the robot holds\n"
    "  pose X Y YAW    where the robot is on its prior map (metres, radians; within 1 m and\n"
    "                  0.5 rad): a lost robot, or one in a look-alike place, is searched for\n"
    "                  near it and put where its scan fits\n"
    "Prints the robot's reply. Exit code 0 when it ends in \"ok\", 1 otherwise (including a\n"
    "socket that cannot be reached), 2 for bad usage.\n";

}  // namespace

int cmd_ctl(int argc, const char* const* argv, std::FILE* out, std::FILE* err) {
  if (argc >= 1 && (std::string_view(argv[0]) == "--help" || std::string_view(argv[0]) == "-h")) {
    std::fputs(kCtlUsage, out);
    return 0;
  }
  if (argc < 2) {
    std::fprintf(err, "strider ctl: needs SOCKET and a request (see `strider ctl --help`)\n");
    return 2;
  }
  const std::string path = argv[0];
  std::string line;
  for (int i = 1; i < argc; ++i) {
    if (i > 1) line += ' ';
    line += argv[i];
  }
  line += '\n';
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (path.size() >= sizeof addr.sun_path) {
    std::fprintf(err, "strider ctl: %s: path too long\n", path.c_str());
    return 2;
  }
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  char ebuf[64];
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0 || ::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    std::fprintf(err, "strider ctl: %s: %s (is the robot running?)\n", path.c_str(),
                 core::errno_text(errno, ebuf, sizeof ebuf));
    if (fd >= 0) ::close(fd);
    return 1;
  }
  if (::send(fd, line.data(), line.size(), MSG_NOSIGNAL) != static_cast<ssize_t>(line.size())) {
    std::fprintf(err, "strider ctl: %s: send: %s\n", path.c_str(),
                 core::errno_text(errno, ebuf, sizeof ebuf));
    ::close(fd);
    return 1;
  }
  std::string reply;
  char buf[4096];
  for (;;) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 5000) <= 0) break;  // the robot answers within a second
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    reply.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  std::fputs(reply.c_str(), out);
  if (reply.empty()) {
    std::fprintf(err, "strider ctl: %s: no reply\n", path.c_str());
    return 1;
  }
  const bool ok = reply.size() >= 3 && reply.compare(reply.size() - 3, 3, "ok\n") == 0;
  return ok ? 0 : 1;
}

}  // namespace strider::app
