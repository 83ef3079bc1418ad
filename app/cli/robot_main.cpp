// strider-robot: what the robot computer runs (docs/robot.md): `run` (a mission on the real
// devices, or a simulated one), `ctl`, `version` and the bench tools, with the same options as
// `strider`. It leaves out the dataset, training and evaluation commands and their libraries.
#include <csignal>
#include <cstdio>
#include <string_view>

#include "run_cli.hpp"
#if STRIDER_ALLOC_COUNTER
#include "strider/core/alloc_counter.hpp"
#endif

namespace {
// Signal handlers can only touch flags; these two are the program's only globals.
volatile std::sig_atomic_t g_stats_request = 0;
volatile std::sig_atomic_t g_stop_request = 0;

constexpr const char* kUsage =
    "usage: strider-robot <command> [options]\n"
    "\n"
    "commands (as in `strider`):\n"
    "  run           a mission: the real robot (a mission without a world) or a simulated one\n"
    "  ctl           talk to a running robot through its control socket\n"
    "  drive-test    the drive stack alone on real SocketCAN / GPIO, wheels off the ground\n"
    "  sim-drives    simulated motor controllers on a real CAN interface\n"
    "  sensor-check  read a real sensor for a few seconds and report\n"
    "  sim-sensor    a simulated sensor on a real pty, tty or UDP\n"
    "  version       print the version and build\n";
}  // namespace

int main(int argc, char** argv) {
  struct sigaction sa {};
  sa.sa_handler = [](int) { g_stats_request = 1; };
  sigemptyset(&sa.sa_mask);
  sigaction(SIGUSR1, &sa, nullptr);
  sa.sa_handler = [](int) { g_stop_request = 1; };
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
#if STRIDER_ALLOC_COUNTER
  const strider::app::CliSignals signals{&g_stats_request, &g_stop_request,
                                         &strider::core::g_count_allocations,
                                         &strider::core::g_allocations};
#else
  const strider::app::CliSignals signals{&g_stats_request, &g_stop_request};
#endif
  if (argc < 2 || strider::app::is_help(argv[1])) {
    std::fputs(kUsage, argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  bool handled = false;
  const int rc =
      strider::app::robot_command(argv[1], argc - 2, argv + 2, stdout, stderr, signals, handled);
  if (handled) return rc;
  std::fprintf(stderr, "strider-robot: unknown command '%s'\n%s", argv[1], kUsage);
  return 2;
}
