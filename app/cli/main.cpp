// strider: the robot program and every tool (datasets, training, evaluation, maps, lidar
// captures), for a workstation; `strider-robot` is the robot computer's subset.
#include <cstdio>

#include "signals.hpp"

int main(int argc, char** argv) {
  const strider::app::CliSignals signals = strider::app::install_cli_signals();
  return strider::app::cli_main(argc, argv, stdout, stderr, signals);
}
