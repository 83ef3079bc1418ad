#include "sensor_options.hpp"

#include <cmath>
#include <cstdlib>
#include <string>

#include "strider/hal/linux/byte_streams.hpp"

namespace strider::app::sensor_cli {

const char* const kCheckUsage =
    "usage: strider sensor-check scip (--device TTY [--baud N] | --tcp HOST:PORT |\n"
    "                                  --usb VID:PID[:SERIAL] [--usb-reset]) [--steps N]\n"
    "                                 [--intensity] [--seconds S]\n"
    "       strider sensor-check mavlink (--device TTY [--baud N] | --udp PORT) [--seconds S]\n"
    "       strider sensor-check lidar --model vlp16|c16 [--port N] [--device-port N]\n"
    "                                  [--source IP] [--seconds S]\n"
    "       strider sensor-check camera --device /dev/videoN [--format YUYV|MJPG|Z16|Y16]\n"
    "                                   [--width W] [--height H] [--seconds S] [--vivid-faults]\n"
    "       strider sensor-check rgbd --device COLOUR_NODE [--format YUYV|MJPG] [--depth "
    "DEPTH_NODE]\n"
    "                                 [--depth-format Z16|Y16] [--width W] [--height H]\n"
    "                                 [--pair-ms MS] [--seconds S]\n"
    "       strider sensor-check usb --usb VID[:PID[:SERIAL]] [--usb-reset] [--watch S]\n"
    "       strider sensor-check robot --robot FILE --sensor NAME [--seconds S]\n"
    "\n"
    "Reads the sensor with Strider's own driver for S seconds (default 5) and prints its\n"
    "identity, its rate and every failure counter (docs/sensors.md). Exit 0 when data came,\n"
    "1 when none did (the last error is named), 2 for bad options.\n"
    "  scip     a Hokuyo: USB tty (/dev/serial/by-id/... or /dev/ttyACM0) or an Ethernet model\n"
    "           (192.168.0.10:10940); --steps 0 (default) takes the sensor's AMIN..AMAX;\n"
    "           --usb reads the CDC data interface's bulk endpoints with libusb (cdc_acm is\n"
    "           detached meanwhile), --usb-reset resets the port first (a wedged sensor)\n"
    "  mavlink  a flight controller's IMU: serial (default 921600 baud) or UDP (listen port)\n"
    "  lidar    a VLP-16 / C16 on UDP (default port 2368; C16 DIFOP on --device-port 2369)\n"
    "  camera   a V4L2 capture node streaming with mmap (default YUYV 640x480); MJPG frames are\n"
    "           decoded too. --vivid-faults drives the vivid test driver's error injection\n"
    "           (error frames, dropped buffers, a disconnect) while it streams\n"
    "  rgbd     the RGB-D camera: YUYV or MJPG colour converted to BGR, a Z16 / Y16 depth node\n"
    "           paired with it by timestamp within --pair-ms (default 10); prints the hand-off\n"
    "           latency (DQBUF of a pair's later frame to both images in the consumer's buffers)\n"
    "  usb      the USB devices that match (hex ids, e.g. 15d1:0000 for a Hokuyo) with their\n"
    "           /dev nodes; --usb-reset resets the first; --watch counts arrivals and removals\n"
    "           for S seconds (kernel uevents)\n"
    "  robot    the sensor NAME (coronal_lidar, horizontal_lidar, spinning_lidar, imu, rgbd) of a\n"
    "           robot file whose backend is linux, at the link its keys give\n";

const char* const kSimUsage =
    "usage: strider sim-sensor scip [--tty PATH | --ffs DIR] [--seconds S] [--rt-priority N]\n"
    "       strider sim-sensor mavlink [--tty PATH] [--seconds S] [--rt-priority N]\n"
    "       strider sim-sensor lidar --to HOST:PORT [--model c16|vlp16] [--seconds S]\n"
    "\n"
    "A simulated sensor on a real link until S seconds pass (default: until SIGINT / SIGTERM):\n"
    "  scip     a UTM-30LX speaking SCIP 2.0 in a 4 x 6 m room, on a new pty (its path printed\n"
    "           as `sim-sensor scip pty=PATH`), on --tty (a USB gadget's /dev/ttyGS0), or as a\n"
    "           FunctionFS gadget function mounted at --ffs DIR (a vendor interface with a bulk\n"
    "           pair; bind the gadget to its UDC once DIR/ep1 exists)\n"
    "  mavlink  a flight controller at rest: HEARTBEAT, and HIGHRES_IMU / ATTITUDE once asked\n"
    "  lidar    a spinning lidar at 600 rpm in a round room of 5 m, sending data packets\n";

int usage(std::FILE* err, const char* cmd, const std::string& what) {
  std::fprintf(err, "strider %s: %s (see `strider %s --help`)\n", cmd, what.c_str(), cmd);
  return 2;
}

bool number(const char* v, double lo, double hi, double& out) {
  char* end = nullptr;
  const double d = std::strtod(v, &end);
  if (end == v || *end != '\0' || !(d >= lo && d <= hi)) return false;
  out = d;
  return true;
}

bool host_port(const std::string& v, std::string& host, std::uint16_t& port) {
  const std::size_t colon = v.rfind(':');
  double p = 0;
  if (colon == std::string::npos || colon == 0 || !number(v.c_str() + colon + 1, 1, 65535, p))
    return false;
  host = v.substr(0, colon);
  port = static_cast<std::uint16_t>(p);
  return true;
}

bool stopped(const CliSignals& s) {
  return s.stop_request != nullptr && *s.stop_request != 0;
}

// Parses the options after the kind; returns 0 or the usage exit code.
int parse(int argc, const char* const* argv, const char* cmd, std::FILE* out, std::FILE* err,
          Options& o, bool& help) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      help = true;
      std::fputs(std::string(cmd) == "sensor-check" ? kCheckUsage : kSimUsage, out);
      return 0;
    }
    if (a == "--intensity") {
      o.intensity = true;
      continue;
    }
    if (a == "--vivid-faults") {
      o.vivid_faults = true;
      continue;
    }
    if (a == "--usb-reset") {
      o.usb_reset = true;
      continue;
    }
    const char* v = i + 1 < argc ? argv[i + 1] : nullptr;
    if (v == nullptr) return usage(err, cmd, a + " needs a value");
    ++i;
    if (a == "--device") {
      o.device = v;
    } else if (a == "--tcp") {
      o.tcp = v;
    } else if (a == "--usb") {
      o.usb = v;
    } else if (a == "--ffs") {
      o.ffs = v;
    } else if (a == "--robot") {
      o.robot = v;
    } else if (a == "--sensor") {
      o.sensor = v;
    } else if (a == "--watch") {
      if (!number(v, 0.1, 3600, o.watch)) return usage(err, cmd, "--watch needs 0.1..3600 s");
    } else if (a == "--source") {
      o.source = v;
    } else if (a == "--model") {
      o.model = v;
    } else if (a == "--tty") {
      o.tty = v;
    } else if (a == "--to") {
      o.to = v;
    } else if (a == "--baud") {
      unsigned constant = 0;
      if (!number(v, 1, 4e6, o.baud) ||
          !hal::linux_backend::baud_constant(static_cast<std::uint32_t>(o.baud), constant)) {
        return usage(err, cmd, "--baud needs a standard rate (9600 ... 3000000)");
      }
    } else if (a == "--seconds") {
      if (!number(v, 0.1, 1e6, o.seconds))
        return usage(err, cmd, "--seconds needs a number in [0.1, 1e6]");
      o.seconds_given = true;
    } else if (a == "--rt-priority") {
      if (!number(v, 1, 99, o.rt_priority)) return usage(err, cmd, "--rt-priority needs 1..99");
    } else if (a == "--steps") {
      if (!number(v, 0, 1440, o.steps)) return usage(err, cmd, "--steps needs 0..1440");
    } else if (a == "--udp") {
      if (!number(v, 1, 65535, o.udp)) return usage(err, cmd, "--udp needs a port 1..65535");
    } else if (a == "--port") {
      if (!number(v, 1, 65535, o.port)) return usage(err, cmd, "--port needs 1..65535");
    } else if (a == "--format") {
      o.format = v;
    } else if (a == "--depth") {
      o.depth = v;
    } else if (a == "--depth-format") {
      o.depth_format = v;
    } else if (a == "--pair-ms") {
      if (!number(v, 0.1, 1000, o.pair_ms)) return usage(err, cmd, "--pair-ms needs 0.1..1000");
    } else if (a == "--width") {
      if (!number(v, 16, 8192, o.width)) return usage(err, cmd, "--width needs 16..8192");
    } else if (a == "--height") {
      if (!number(v, 16, 8192, o.height)) return usage(err, cmd, "--height needs 16..8192");
    } else if (a == "--device-port") {
      if (!number(v, 1, 65535, o.device_port))
        return usage(err, cmd, "--device-port needs 1..65535");
    } else {
      return usage(err, cmd, "unknown option '" + a + "'");
    }
  }
  return 0;
}

}  // namespace strider::app::sensor_cli
