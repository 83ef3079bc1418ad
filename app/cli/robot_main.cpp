// strider-robot: what the robot computer runs (docs/robot.md): `run` (a mission on the real
// devices, or a simulated one), `ctl`, `version` and the bench tools, with the same options as
// `strider`. It leaves out the dataset, training and evaluation commands and their libraries.
#include <cstdio>
#include <string_view>

#include "run_cli.hpp"
#include "signals.hpp"

namespace {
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
  const strider::app::CliSignals signals = strider::app::install_cli_signals();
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
