#pragma once
// Private to sensor-check and sim-sensor: their shared options and helpers.
#include <cstdint>
#include <cstdio>
#include <string>

#include "strider/app/cli.hpp"
#include "strider/hal/lidar/packets.hpp"

namespace strider::app::sensor_cli {

extern const char* const kCheckUsage;
extern const char* const kSimUsage;

int usage(std::FILE* err, const char* cmd, const std::string& what);
bool number(const char* v, double lo, double hi, double& out);
bool host_port(const std::string& v, std::string& host, std::uint16_t& port);
bool stopped(const CliSignals& s);

struct Options {
  std::string device, tcp, source, model = "c16", tty, to, usb, ffs, robot, sensor;
  bool usb_reset = false;
  double watch = 0;
  double baud = 0, seconds = 5.0, steps = 0, udp = 0, port = hal::lidar::kDefaultDataPort;
  double device_port = 0;
  double rt_priority = 0;  // sim-sensor: SCHED_FIFO priority (0: normal scheduling)
  bool intensity = false;
  bool seconds_given = false;
  bool vivid_faults = false;
  std::string format = "YUYV";
  std::string depth, depth_format = "Z16";
  double width = 640, height = 480, pair_ms = 10;
};

// Parses argv[1..] (argv[0] is the kind); returns non-zero (the exit code) on bad usage.
int parse(int argc, const char* const* argv, const char* cmd, std::FILE* out, std::FILE* err,
          Options& o, bool& help);

}  // namespace strider::app::sensor_cli
