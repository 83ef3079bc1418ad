// strider-drive: the bench tools alone (drive-test, sim-drives, sensor-check, sim-sensor), without
// the perception and mapping libraries: what a robot computer needs to bring up its motors, and
// what the target test bed boots into its emulated machines.
#include <csignal>
#include <cstdio>
#include <cstring>

#include "drive_test.hpp"
#include "sensor_cli.hpp"

namespace {
volatile std::sig_atomic_t g_stop_request = 0;  // set by SIGINT / SIGTERM only
}  // namespace

int main(int argc, char** argv) {
  struct sigaction sa {};
  sa.sa_handler = [](int) { g_stop_request = 1; };
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  const strider::app::CliSignals signals{nullptr, &g_stop_request};
  if (argc >= 2 && std::strcmp(argv[1], "drive-test") == 0) {
    return strider::app::cmd_drive_test(argc - 2, argv + 2, stdout, stderr, signals);
  }
  if (argc >= 2 && std::strcmp(argv[1], "sim-drives") == 0) {
    return strider::app::cmd_sim_drives(argc - 2, argv + 2, stdout, stderr, signals);
  }
  if (argc >= 2 && std::strcmp(argv[1], "sensor-check") == 0) {
    return strider::app::cmd_sensor_check(argc - 2, argv + 2, stdout, stderr, signals);
  }
  if (argc >= 2 && std::strcmp(argv[1], "sim-sensor") == 0) {
    return strider::app::cmd_sim_sensor(argc - 2, argv + 2, stdout, stderr, signals);
  }
  std::fputs(
      "usage: strider-drive drive-test|sim-drives|sensor-check|sim-sensor [options] "
      "(`--help` for each)\n",
      stderr);
  return 2;
}
