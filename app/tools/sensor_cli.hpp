#pragma once
// Bench tools for the sensors on Linux:
//   strider sensor-check scip|mavlink|lidar ...  reads a real sensor with Strider's driver for a
//                                                few seconds and prints what it is and how it
//                                                behaves (identity, rate, every failure counter)
//   strider sim-sensor scip|mavlink|lidar ...    a simulated sensor on a real link (a new pty,
//                                                a given tty, or UDP): the peer for sensor-check,
//                                                the wire tests and the target test bed
#include <cstdio>

#include "strider/app/cli.hpp"

namespace strider::app {

int cmd_sensor_check(int argc, const char* const* argv, std::FILE* out, std::FILE* err,
                     const CliSignals& signals);
int cmd_sim_sensor(int argc, const char* const* argv, std::FILE* out, std::FILE* err,
                   const CliSignals& signals);

}  // namespace strider::app
