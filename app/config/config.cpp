#include "strider/app/config.hpp"
#include "strider/hal/linux/usb.hpp"
#include "strider/perception/point_ring.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include "strider/core/arena.hpp"
#include "strider/hal/sim/sim_world.hpp"
#include "task_table.hpp"

namespace strider::app {

namespace {

namespace fs = std::filesystem;

std::string fmt_num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string describe(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null:
      return "nothing";
    case YAML::NodeType::Scalar:
      return "'" + n.Scalar() + "'";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a mapping";
    default:
      return "an undefined value";
  }
}

// Walks one YAML mapping, remembers which keys were read, and rejects the rest in finish().
class Reader {
 public:
  Reader(const YAML::Node& node, std::string file, std::string path)
      : node_(node), file_(std::move(file)), path_(std::move(path)) {
    if (!node_.IsMap()) fail_here("expected a mapping, got " + describe(node_));
  }

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw ConfigError(file_ + ": " + key_path(key) + ": " + what);
  }
  [[noreturn]] void fail_here(const std::string& what) const {
    throw ConfigError(file_ + ": " + (path_.empty() ? "(top level)" : path_) + ": " + what);
  }

  [[nodiscard]] bool has(const char* key) const { return static_cast<bool>(node_[key]); }

  double number(const char* key, double lo, double hi) {
    const std::string expect = "a number in [" + fmt_num(lo) + ", " + fmt_num(hi) + "]";
    const YAML::Node n = get(key, expect);
    double v = 0.0;
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || !std::isfinite(v)) {
      fail(key, "expected " + expect + ", got " + describe(n));
    }
    if (v < lo || v > hi) fail(key, "expected " + expect + ", got " + fmt_num(v));
    return v;
  }

  double number_or(const char* key, double fallback, double lo, double hi) {
    return has(key) ? number(key, lo, hi) : (mark(key), fallback);
  }

  std::int64_t integer(const char* key, std::int64_t lo, std::int64_t hi) {
    const std::string expect =
        "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    const YAML::Node n = get(key, expect);
    std::int64_t v = 0;
    if (!n.IsScalar() || !YAML::convert<std::int64_t>::decode(n, v)) {
      fail(key, "expected " + expect + ", got " + describe(n));
    }
    if (v < lo || v > hi) fail(key, "expected " + expect + ", got " + std::to_string(v));
    return v;
  }

  bool boolean(const char* key) {
    const YAML::Node n = get(key, "true or false");
    bool v = false;
    if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v)) {
      fail(key, "expected true or false, got " + describe(n));
    }
    return v;
  }

  std::string string(const char* key) {
    const YAML::Node n = get(key, "a string");
    if (!n.IsScalar() || n.Scalar().empty()) {
      fail(key, "expected a non-empty string, got " + describe(n));
    }
    return n.Scalar();
  }

  std::string choice(const char* key, std::initializer_list<const char*> options) {
    std::string list;
    for (const char* o : options) list += (list.empty() ? "" : ", ") + std::string(o);
    const YAML::Node n = get(key, "one of: " + list);
    if (n.IsScalar()) {
      for (const char* o : options) {
        if (n.Scalar() == o) return o;
      }
    }
    fail(key, "expected one of: " + list + ", got " + describe(n));
  }

  // A fixed-length list of numbers.
  template <std::size_t N>
  std::array<double, N> numbers(const char* key, double lo, double hi) {
    const std::string expect =
        "a list of " + std::to_string(N) + " numbers in [" + fmt_num(lo) + ", " + fmt_num(hi) + "]";
    const YAML::Node n = get(key, expect);
    if (!n.IsSequence() || n.size() != N) fail(key, "expected " + expect + ", got " + describe(n));
    std::array<double, N> out{};
    for (std::size_t i = 0; i < N; ++i) {
      double v = 0.0;
      if (!n[i].IsScalar() || !YAML::convert<double>::decode(n[i], v) || !std::isfinite(v) ||
          v < lo || v > hi) {
        fail(key + std::string("[") + std::to_string(i) + "]",
             "expected a number in [" + fmt_num(lo) + ", " + fmt_num(hi) + "], got " +
                 describe(n[i]));
      }
      out[i] = v;
    }
    return out;
  }

  Reader child(const char* key) {
    const YAML::Node n = get(key, "a mapping");
    return Reader(n, file_, key_path(key));
  }

  // A list; each element handed to `each(Reader-or-node, index)`.
  YAML::Node sequence(const char* key, std::size_t min_len, std::size_t max_len) {
    const std::string expect =
        "a list of " + std::to_string(min_len) + ".." + std::to_string(max_len) + " entries";
    const YAML::Node n = get(key, expect);
    if (!n.IsSequence() || n.size() < min_len || n.size() > max_len) {
      fail(key, "expected " + expect + ", got " +
                    (n.IsSequence() ? std::to_string(n.size()) + " entries" : describe(n)));
    }
    return n;
  }

  Reader element(const YAML::Node& seq, const char* key, std::size_t i) const {
    return Reader(seq[i], file_, key_path(key) + "[" + std::to_string(i) + "]");
  }

  [[nodiscard]] const std::string& file() const { return file_; }
  [[nodiscard]] std::string key_path(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
  }

  // Every key in the mapping must have been read.
  void finish() const {
    for (const auto& kv : node_) {
      const std::string key = kv.first.as<std::string>();
      if (seen_.count(key) == 0) {
        std::string known;
        for (const auto& s : seen_) known += (known.empty() ? "" : ", ") + s;
        fail(key, "unknown key (expected one of: " + known + ")");
      }
    }
  }

  void mark(const char* key) { seen_.insert(key); }

 private:
  YAML::Node get(const char* key, const std::string& expect) {
    mark(key);
    YAML::Node n = node_[key];
    if (!n) fail(key, "missing key (expected " + expect + ")");
    return n;
  }

  YAML::Node node_;
  std::string file_;
  std::string path_;
  std::set<std::string> seen_;
};

YAML::Node load_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot read file");
  std::stringstream ss;
  ss << in.rdbuf();
  try {
    YAML::Node n = YAML::Load(ss.str());
    if (!n || n.IsNull()) throw ConfigError(path + ": (top level): file is empty");
    return n;
  } catch (const YAML::ParserException& e) {
    throw ConfigError(path + ":" + std::to_string(e.mark.line + 1) + ":" +
                      std::to_string(e.mark.column + 1) + ": YAML syntax error: " + e.msg);
  }
}

std::string resolve(const std::string& base_file, const std::string& rel) {
  const fs::path p(rel);
  if (p.is_absolute()) return p.lexically_normal().string();
  return (fs::path(base_file).parent_path() / p).lexically_normal().string();
}

MountConfig read_mount(Reader& parent) {
  Reader r = parent.child("mount");
  MountConfig m;
  const auto xyz = r.numbers<3>("xyz", -10.0, 10.0);
  const auto rpy = r.numbers<3>("rpy", -2.0 * M_PI, 2.0 * M_PI);
  std::copy(xyz.begin(), xyz.end(), m.xyz);
  std::copy(rpy.begin(), rpy.end(), m.rpy);
  r.finish();
  return m;
}

// Backends: `sim` calls the simulated sensor; `wire` runs the Linux driver against the
// simulated device through real kernel interfaces (pty, loopback UDP); `linux` is the real
// device (docs/sensors.md). A camera has no `wire` (no V4L2 device to simulate on a host).
std::string read_backend(Reader& r, bool wire = true) {
  if (!wire) return r.choice("backend", {"sim", "linux"});
  return r.choice("backend", {"sim", "wire", "linux"});
}

std::string optional_string(Reader& r, const char* key) {
  return r.has(key) ? r.string(key) : (r.mark(key), std::string());
}

ScannerConfig read_scanner(Reader r) {
  ScannerConfig s;
  s.backend = read_backend(r);
  s.device = optional_string(r, "device");
  s.tcp = optional_string(r, "tcp");
  s.usb = optional_string(r, "usb");
  s.usb_reset = r.has("usb_reset") ? r.boolean("usb_reset") : (r.mark("usb_reset"), false);
  s.baud = static_cast<std::uint32_t>(r.has("baud") ? r.integer("baud", 9600, 3000000)
                                                    : (r.mark("baud"), 115200));
  if (!s.tcp.empty()) {
    const std::size_t colon = s.tcp.rfind(':');
    if (colon == std::string::npos || colon == 0 || colon + 1 == s.tcp.size())
      r.fail("tcp", "expected HOST:PORT (192.168.0.10:10940), got '" + s.tcp + "'");
  }
  if (!s.usb.empty()) {
    hal::linux_backend::UsbMatch m;
    if (!hal::linux_backend::parse_usb_match(s.usb, m) || m.any_product)
      r.fail("usb", "expected VID:PID[:SERIAL] in hex (15d1:0000), got '" + s.usb + "'");
  }
  if (s.backend == "linux") {
    const int links = static_cast<int>(!s.device.empty()) + static_cast<int>(!s.tcp.empty()) +
                      static_cast<int>(!s.usb.empty());
    if (links != 1) r.fail("backend", "linux needs exactly one of device (a tty), tcp or usb");
  }
  s.rate_hz = r.number("rate_hz", 1.0, 100.0);
  s.steps = static_cast<std::uint32_t>(r.integer("steps", 2, 10000));
  s.fov_deg = r.number("fov_deg", 1.0, 360.0);
  s.range_min = r.number("range_min", 0.0, 10.0);
  s.range_max = r.number("range_max", 0.1, 200.0);
  if (s.range_max <= s.range_min) r.fail("range_max", "expected a value above range_min");
  s.mount = read_mount(r);
  r.finish();
  return s;
}

GpioLineConfig read_gpio(Reader r, bool input) {
  GpioLineConfig g;
  g.backend = r.choice("backend", {"sim", "gpiod"});
  g.chip = r.string("chip");
  if (r.has("line_name")) {
    g.line_name = r.string("line_name");
    if (r.has("line")) r.fail("line", "expected either line or line_name, not both");
    r.mark("line");
  } else {
    r.mark("line_name");
    g.line = static_cast<std::uint32_t>(r.integer("line", 0, 1023));
  }
  g.active_low = r.boolean("active_low");
  if (input) g.debounce_s = r.number("debounce", 0.0, 0.5);
  r.finish();
  return g;
}

RobotConfig read_robot(const std::string& file) {
  Reader top(load_file(file), file, "");
  Reader r = top.child("robot");
  top.finish();
  RobotConfig rc;
  rc.file = file;
  rc.name = r.string("name");

  {
    Reader b = r.child("base");
    rc.base.type = b.choice("type", {"skid_steer", "differential"});
    rc.base.track_width = b.number("track_width", 0.05, 5.0);
    rc.base.wheel_radius = b.number("wheel_radius", 0.01, 2.0);
    rc.base.skid_multiplier = b.number("skid_multiplier", 1.0, 5.0);
    {
      Reader fp = b.child("footprint");
      rc.base.length = fp.number("length", 0.05, 10.0);
      rc.base.width = fp.number("width", 0.05, 10.0);
      fp.finish();
    }
    auto& l = rc.base.limits;
    l.max_linear = b.number("max_speed", 0.01, 5.0);
    l.max_angular = b.number("max_yaw_rate", 0.01, 10.0);
    l.max_linear_accel = b.number("max_accel", 0.01, 20.0);
    l.max_angular_accel = b.number("max_yaw_accel", 0.01, 50.0);
    l.max_linear_jerk = b.number("max_jerk", 0.05, 500.0);
    l.max_angular_jerk = b.number("max_yaw_jerk", 0.05, 2000.0);
    l.command_timeout = core::from_seconds(b.number("command_timeout", 0.02, 5.0));
    rc.base.climbs_stairs =
        b.has("climbs_stairs") ? b.boolean("climbs_stairs") : (b.mark("climbs_stairs"), false);
    b.finish();
  }

  {
    Reader s = r.child("sensors");
    if (s.has("coronal_lidar")) rc.coronal_lidar = read_scanner(s.child("coronal_lidar"));
    s.mark("coronal_lidar");
    if (s.has("horizontal_lidar")) rc.horizontal_lidar = read_scanner(s.child("horizontal_lidar"));
    s.mark("horizontal_lidar");
    if (s.has("spinning_lidar")) {
      Reader l = s.child("spinning_lidar");
      SpinningLidarConfig c;
      c.backend = read_backend(l);
      c.model = l.choice("model", {"c16", "vlp16"});
      c.data_port = static_cast<std::uint16_t>(l.has("data_port") ? l.integer("data_port", 1, 65535)
                                                                  : (l.mark("data_port"), 2368));
      c.device_port = static_cast<std::uint16_t>(
          l.has("device_port") ? l.integer("device_port", 0, 65535)
                               : (l.mark("device_port"), c.model == "c16" ? 2369 : 0));
      c.source = optional_string(l, "source");
      c.channels = static_cast<std::uint16_t>(l.integer("channels", 1, 128));
      c.rate_hz = l.number("rate_hz", 5.0, 20.0);
      c.azimuth_step_deg = l.number("azimuth_step_deg", 0.05, 2.0);
      c.fov_min_deg = l.number("fov_min_deg", -90.0, 90.0);
      c.fov_max_deg = l.number("fov_max_deg", -90.0, 90.0);
      if (c.fov_max_deg < c.fov_min_deg) l.fail("fov_max_deg", "expected a value >= fov_min_deg");
      c.range_min = l.number("range_min", 0.0, 10.0);
      c.range_max = l.number("range_max", 1.0, 300.0);
      c.mount = read_mount(l);
      l.finish();
      rc.spinning_lidar = c;
    }
    s.mark("spinning_lidar");
    if (s.has("rgbd")) {
      Reader c = s.child("rgbd");
      RgbdConfig g;
      g.backend = read_backend(c, false);
      g.device = optional_string(c, "device");
      g.depth_device = optional_string(c, "depth_device");
      g.color_format = c.has("color_format") ? c.choice("color_format", {"YUYV", "MJPG"})
                                             : (c.mark("color_format"), std::string("YUYV"));
      g.depth_format = c.has("depth_format") ? c.choice("depth_format", {"Z16", "Y16"})
                                             : (c.mark("depth_format"), std::string("Z16"));
      g.pair_ms = c.number_or("pair_ms", 10.0, 0.1, 1000.0);
      if (g.backend == "linux" && g.device.empty())
        c.fail("device", "backend linux needs the colour node (/dev/videoN or /dev/v4l/by-id/...)");
      g.width = static_cast<std::uint32_t>(c.integer("width", 16, 4096));
      g.height = static_cast<std::uint32_t>(c.integer("height", 16, 4096));
      g.rate_hz = c.number("rate_hz", 1.0, 120.0);
      g.fx = c.number("fx", 1.0, 1e5);
      g.fy = c.number("fy", 1.0, 1e5);
      g.cx = c.number("cx", 0.0, static_cast<double>(g.width));
      g.cy = c.number("cy", 0.0, static_cast<double>(g.height));
      g.range_max = c.number("range_max", 0.5, 65.0);
      g.mount = read_mount(c);
      c.finish();
      rc.rgbd = g;
    }
    s.mark("rgbd");
    {
      Reader i = s.child("imu");
      rc.imu.backend = read_backend(i);
      rc.imu.device = optional_string(i, "device");
      rc.imu.udp_port = static_cast<std::uint16_t>(
          i.has("udp_port") ? i.integer("udp_port", 1, 65535) : (i.mark("udp_port"), 0));
      rc.imu.baud = static_cast<std::uint32_t>(i.has("baud") ? i.integer("baud", 9600, 4000000)
                                                             : (i.mark("baud"), 921600));
      if (rc.imu.backend == "linux" && rc.imu.device.empty() == (rc.imu.udp_port == 0))
        i.fail("backend", "linux needs exactly one of device (a tty) or udp_port");
      rc.imu.rate_hz = i.number("rate_hz", 10.0, 2000.0);
      rc.imu.mount = read_mount(i);
      i.finish();
    }
    s.finish();
  }

  {
    Reader c = r.child("can");
    rc.can.backend = c.choice("backend", {"sim", "socketcan"});
    rc.can.interface_name = c.string("interface");
    rc.can.rx_queue = static_cast<std::uint32_t>(c.integer("rx_queue", 16, 65536));
    c.finish();
  }

  {
    Reader d = r.child("drives");
    DrivesConfig& dc = rc.drives;
    dc.protocol = d.choice("protocol", {"cia402", "odrive"});
    const bool odrive = dc.protocol == "odrive";
    dc.mode =
        d.choice("mode", {"profile_velocity", "cyclic_velocity"}) == std::string("profile_velocity")
            ? std::int8_t{3}
            : std::int8_t{9};
    std::vector<std::uint8_t> all;
    for (const char* side : {"left", "right"}) {
      const YAML::Node ids = d.sequence(side, 1, 4);
      auto& out = std::string(side) == "left" ? dc.left : dc.right;
      for (std::size_t i = 0; i < ids.size(); ++i) {
        int v = 0;
        const std::string key = std::string(side) + "[" + std::to_string(i) + "]";
        if (!ids[i].IsScalar() || !YAML::convert<int>::decode(ids[i], v) || v < (odrive ? 0 : 1) ||
            v > (odrive ? 63 : 127)) {
          d.fail(key, odrive ? "expected an ODrive axis node id in [0, 63], got " + describe(ids[i])
                             : "expected a CANopen node id in [1, 127], got " + describe(ids[i]));
        }
        if (std::find(all.begin(), all.end(), v) != all.end()) {
          d.fail(key, "node id " + std::to_string(v) + " used twice");
        }
        all.push_back(static_cast<std::uint8_t>(v));
        out.push_back(static_cast<std::uint8_t>(v));
      }
    }
    dc.gear_ratio = d.number("gear_ratio", 0.01, 1000.0);
    dc.encoder_counts_per_rev = d.number("encoder_counts_per_rev", 1.0, 1e7);
    dc.invert_right = d.boolean("invert_right");
    dc.host_node_id = static_cast<std::uint8_t>(d.integer("host_node_id", 1, 127));
    if (std::find(all.begin(), all.end(), dc.host_node_id) != all.end()) {
      d.fail("host_node_id",
             "expected a node id no drive uses, got " + std::to_string(dc.host_node_id));
    }
    dc.heartbeat_period_s = d.number("heartbeat_period", 0.01, 10.0);
    dc.heartbeat_timeout_s = d.number("heartbeat_timeout", 0.02, 30.0);
    if (dc.heartbeat_timeout_s <= dc.heartbeat_period_s) {
      d.fail("heartbeat_timeout",
             "expected more than heartbeat_period (" + fmt_num(dc.heartbeat_period_s) + " s)");
    }
    dc.transition_timeout_s = d.number("transition_timeout", 0.01, 10.0);
    dc.sync = d.boolean("sync");
    dc.quick_stop_decel = d.number("quick_stop_decel", 0.1, 1000.0);
    d.finish();
  }

  {
    Reader sm = r.child("sim");
    rc.sim.drive_time_constant = sm.number("drive_time_constant", 0.001, 5.0);
    rc.sim.collision_height = sm.number("collision_height", 0.05, 5.0);
    Reader od = sm.child("odometry");
    rc.sim.odometry_scale_error = od.number("scale_error", -0.5, 0.5);
    rc.sim.odometry_yaw_drift = od.number("yaw_drift", 0.0, 1.0);
    rc.sim.pose_xy_noise = od.number("xy_noise", 0.0, 1.0);
    rc.sim.pose_yaw_noise = od.number("yaw_noise", 0.0, 1.0);
    od.finish();
    Reader rn = sm.child("range_noise");
    rc.sim.range_sigma_near = rn.number("sigma_near", 0.0, 1.0);
    rc.sim.range_sigma_far = rn.number("sigma_far", 0.0, 1.0);
    rc.sim.range_near_limit = rn.number("near_limit", 0.0, 1000.0);
    rc.sim.grazing_deg = rn.number("grazing_deg", 1.0, 90.0);
    rn.finish();
    rc.sim.depth_noise_k = sm.number("depth_noise_k", 0.0, 0.1);
    sm.finish();
  }

  {
    Reader g = r.child("gpio");
    rc.estop = read_gpio(g.child("estop"), true);
    rc.motor_enable = read_gpio(g.child("motor_enable"), false);
    g.finish();
  }
  {
    Reader sf = r.child("safety");
    rc.safety.control_slip_limit =
        static_cast<std::uint32_t>(sf.integer("control_slip_limit", 0, 50));
    rc.safety.quick_stop_time = sf.number("quick_stop_time", 0.05, 10.0);
    sf.finish();
  }
  if (r.has("control")) {
    Reader c = r.child("control");
    rc.control.socket = optional_string(c, "socket");
    if (!rc.control.socket.empty() && rc.control.socket.size() >= 100) {
      c.fail("socket", "expected a path shorter than 100 characters (sun_path), got '" +
                           rc.control.socket + "'");
    }
    rc.control.group = optional_string(c, "group");
    rc.control.startup_timeout = c.number_or("startup_timeout", 10.0, 0.5, 600.0);
    c.finish();
  } else {
    r.mark("control");
  }
  r.finish();
  return rc;
}

perception::GridExtent read_grid(Reader r, double max_cells) {
  perception::GridExtent g;
  const auto mn = r.numbers<3>("min", -10000.0, 10000.0);
  const auto mx = r.numbers<3>("max", -10000.0, 10000.0);
  g.voxel = r.number("voxel", 0.01, 10.0);
  for (int a = 0; a < 3; ++a) {
    g.min[a] = mn[static_cast<std::size_t>(a)];
    g.max[a] = mx[static_cast<std::size_t>(a)];
    if (g.max[a] <= g.min[a]) {
      r.fail("max", "expected each axis above min (axis " + std::to_string(a) + ")");
    }
    const double cells = (g.max[a] - g.min[a]) / g.voxel;
    if (std::fabs(cells - std::round(cells)) > 1e-6 * std::max(1.0, cells)) {
      r.fail("voxel", "expected a voxel size that divides the extent on axis " + std::to_string(a) +
                          " (" + fmt_num(g.max[a] - g.min[a]) + " m)");
    }
  }
  if (static_cast<double>(g.total_cells()) > max_cells) {
    r.fail("voxel", "expected at most " + fmt_num(max_cells) + " cells, the extent gives " +
                        fmt_num(static_cast<double>(g.total_cells())));
  }
  r.finish();
  return g;
}

void read_navigation(Reader& r, NavigationConfig& n) {
  {
    Reader m = r.child("mapping");
    perception::OccupancyParams& o = n.mapping;
    o.resolution = m.number("resolution", 0.01, 1.0);
    n.map_margin = m.number("margin", 0.0, 100.0);
    o.free_thresh = m.number("free_thresh", 0.0, 1.0);
    o.occupied_thresh = m.number("occupied_thresh", 0.0, 1.0);
    if (o.free_thresh >= o.occupied_thresh) {
      m.fail("free_thresh",
             "expected a value below occupied_thresh (" + fmt_num(o.occupied_thresh) + ")");
    }
    o.max_range = m.number("max_range", 0.5, 200.0);
    o.max_height = m.number("max_height", 0.1, 10.0);
    o.local_counters = m.boolean("local_counters");
    o.use_visit_threshold = m.boolean("use_visit_threshold");
    o.visit_threshold = static_cast<std::uint32_t>(m.integer("visit_threshold", 1, 1000));
    o.height_threshold = m.boolean("height_threshold");
    o.floor_height = m.number("floor_height", 0.0, 1.0);
    o.slope_threshold = m.boolean("slope_threshold");
    o.slope_max_deg = m.number("slope_max_deg", 0.0, 45.0);
    o.smoothing = m.boolean("smoothing");
    o.canny = m.boolean("canny");
    o.canny_low = m.number("canny_low", 0.0, 2000.0);
    o.canny_high = m.number("canny_high", 0.0, 2000.0);
    if (o.canny_low > o.canny_high) m.fail("canny_low", "expected at most canny_high");
    m.finish();
  }
  {
    Reader c = r.child("costmap");
    n.local_size = c.number("local_size", 2.0, 50.0);
    n.inflation.inflation_radius = c.number("inflation_radius", 0.0, 10.0);
    n.inflation.cost_scaling_factor = c.number("cost_scaling_factor", 0.01, 100.0);
    n.obstacle_min_height = c.number("obstacle_min_height", 0.0, 1.0);
    n.obstacle_max_height = c.number("obstacle_max_height", 0.1, 10.0);
    n.obstacle_range = c.number("obstacle_range", 0.1, 100.0);
    n.raytrace_range = c.number("raytrace_range", 0.1, 100.0);
    n.depth_stride = static_cast<std::uint32_t>(c.integer("depth_stride", 1, 64));
    c.finish();
  }
  {
    Reader g = r.child("planner");
    nav::PlannerParams& pp = n.planner;
    pp.use_astar = g.choice("algorithm", {"astar", "dijkstra"}) == std::string("astar");
    pp.allow_unknown = g.boolean("allow_unknown");
    pp.unknown_cost = static_cast<std::uint8_t>(g.integer("unknown_cost", 0, 252));
    pp.neutral_cost = g.number("neutral_cost", 1.0, 1000.0);
    pp.cost_factor = g.number("cost_factor", 0.0, 10.0);
    pp.time_budget_s = g.number("time_budget", 0.001, 10.0);
    n.navigator.replan_period = g.number("replan_period", 0.1, 600.0);
    g.finish();
  }
  {
    Reader d = r.child("dwa");
    nav::DwaParams& dp = n.dwa;
    dp.sim_time = d.number("sim_time", 0.2, 10.0);
    dp.v_samples = static_cast<int>(d.integer("v_samples", 2, 200));
    dp.w_samples = static_cast<int>(d.integer("w_samples", 2, 200));
    const std::string mode = d.choice("step_mode", {"fine", "coarse", "hybrid", "continuous"});
    (void)nav::parse_step_mode(mode.c_str(), dp.mode);
    const auto fine = d.numbers<2>("fine_step", 0.01, 10.0);
    const auto coarse = d.numbers<2>("coarse_step", 0.01, 10.0);
    dp.fine_step = fine[0];
    dp.fine_angle = fine[1];
    dp.coarse_step = coarse[0];
    dp.coarse_angle = coarse[1];
    if (coarse[0] < fine[0] || coarse[1] < fine[1]) {
      d.fail("coarse_step", "expected a step at least the fine one in both parts");
    }
    dp.switch_distance = d.number("switch_distance", 0.0, 20.0);
    dp.path_scale = d.number("path_scale", 0.0, 100.0);
    dp.goal_scale = d.number("goal_scale", 0.0, 100.0);
    dp.obstacle_scale = d.number("obstacle_scale", 0.0, 100.0);
    dp.heading_scale = d.number("heading_scale", 0.0, 100.0);
    dp.lookahead = d.number("lookahead", 0.2, 20.0);
    dp.rotate_enter = d.number("rotate_enter", 0.0, 3.2);
    dp.rotate_exit = d.number("rotate_exit", 0.0, 3.2);
    if (dp.rotate_exit > dp.rotate_enter) d.fail("rotate_exit", "expected at most rotate_enter");
    dp.oscillation_reset = d.number("oscillation_reset", 0.0, 10.0);
    dp.goal_tolerance = d.number("goal_tolerance", 0.02, 5.0);
    d.finish();
  }
  {
    Reader v = r.child("recovery");
    nav::NavigatorParams& np = n.navigator;
    np.progress_distance = v.number("progress_distance", 0.01, 10.0);
    np.progress_time = v.number("progress_time", 0.5, 600.0);
    np.max_recoveries = static_cast<std::uint32_t>(v.integer("max_recoveries", 0, 100));
    np.max_plan_failures = static_cast<std::uint32_t>(v.integer("max_plan_failures", 1, 100));
    np.goal_time_limit = v.number("goal_time_limit", 1.0, 1e5);
    np.recovery.clear_radius = v.number("clear_radius", 0.1, 50.0);
    np.recovery.rotate_angle = v.number("rotate_angle", 0.1, 20.0);
    np.recovery.rotate_time = v.number("rotate_time", 0.5, 600.0);
    np.recovery.backup_distance = v.number("backup_distance", 0.0, 5.0);
    np.recovery.backup_speed = v.number("backup_speed", 0.01, 2.0);
    np.recovery.backup_time = v.number("backup_time", 0.5, 600.0);
    v.finish();
  }
  {
    Reader b = r.child("backpressure");
    n.backpressure_chunks = static_cast<std::uint32_t>(b.integer("max_queued_chunks", 1, 1000));
    n.backpressure_speed = b.number("speed_share", 0.05, 1.0);
    b.finish();
  }
}

void read_structures(Reader& r, perception::StructureParams& s) {
  s.floor_max_z = r.number("floor_max_z", 0.0, 0.5);
  s.wall_full = r.number("wall_full", 0.05, 10.0);
  {
    Reader d = r.child("doors");
    const auto w = d.numbers<2>("width", 0.3, 5.0);
    if (w[1] < w[0]) d.fail("width", "expected [min, max] with min <= max");
    s.door_min_width = w[0];
    s.door_max_width = w[1];
    s.door_jamb = d.number("jamb", 0.1, 2.0);
    s.door_wall_height = d.number("wall_height", 0.1, 10.0);
    s.door_clearance = d.number("clearance", 0.1, 2.0);
    s.door_floor_depth = d.number("floor_depth", 0.1, 3.0);
    s.door_threshold = d.number("threshold", 0.0, 1.0);
    d.finish();
  }
  {
    Reader st = r.child("stairs");
    const auto rise = st.numbers<2>("rise", 0.03, 0.5);
    const auto run = st.numbers<2>("run", 0.1, 1.0);
    if (rise[1] < rise[0]) st.fail("rise", "expected [min, max] with min <= max");
    if (run[1] < run[0]) st.fail("run", "expected [min, max] with min <= max");
    s.rise_min = rise[0];
    s.rise_max = rise[1];
    s.run_min = run[0];
    s.run_max = run[1];
    s.stair_min_steps = static_cast<std::uint32_t>(st.integer("min_steps", 3, 100));
    s.stair_min_steps_open =
        static_cast<std::uint32_t>(st.integer("min_steps_open", 3, s.stair_min_steps));
    s.stair_min_width = st.number("min_width", 0.2, 10.0);
    s.stair_threshold = st.number("threshold", 0.0, 1.0);
    st.finish();
  }
  s.nms_radius = r.number("nms_radius", 0.1, 5.0);
  s.merge_radius = r.number("merge_radius", 0.1, 5.0);
  s.max_doors = static_cast<std::uint32_t>(r.integer("max_doors", 1, 100000));
  s.max_stairs = static_cast<std::uint32_t>(r.integer("max_stairs", 1, 100000));
  r.finish();
}

void read_stair_vision(Reader& r, const std::string& file, StairVisionConfig& c) {
  c.enabled = r.boolean("enabled");
  c.model = resolve(file, r.string("model"));
  perception::StairVisionParams& v = c.vision;
  const auto kernel = r.numbers<2>("dilate_kernel", 1, 63);
  v.dilate_width = static_cast<std::uint32_t>(kernel[0]);
  v.dilate_height = static_cast<std::uint32_t>(kernel[1]);
  if (kernel[0] != std::floor(kernel[0]) || kernel[1] != std::floor(kernel[1])) {
    r.fail("dilate_kernel", "expected whole pixels [width, height]");
  }
  const auto canny = r.numbers<2>("canny", 1, 2000);
  if (canny[1] < canny[0]) r.fail("canny", "expected [low, high] with low <= high");
  v.canny_low = static_cast<std::uint32_t>(canny[0]);
  v.canny_high = static_cast<std::uint32_t>(canny[1]);
  {
    Reader h = r.child("hough");
    v.hough_rho = h.number("rho", 0.1, 10.0);
    v.hough_theta_deg = h.number("theta_deg", 0.1, 45.0);
    v.hough_threshold = static_cast<std::uint32_t>(h.integer("threshold", 2, 100000));
    v.min_line_length = static_cast<std::uint32_t>(h.integer("min_length", 2, 10000));
    v.max_line_gap = static_cast<std::uint32_t>(h.integer("max_gap", 0, 1000));
    v.max_lines = static_cast<std::uint32_t>(h.integer("max_lines", 8, 100000));
    v.hough_track_edges = h.boolean("track_edges");
    h.finish();
  }
  v.max_line_angle_deg = r.number("max_line_angle_deg", 1.0, 90.0);
  v.duplicate_px = r.number("duplicate_px", 0.0, 100.0);
  v.group_slope_deg = r.number("group_slope_deg", 0.0, 45.0);
  v.group_window_px = r.number("group_window_px", 1.0, 2000.0);
  v.min_group_lines = static_cast<std::uint32_t>(r.integer("min_group_lines", 2, 64));
  v.edge_depth_px = static_cast<std::uint32_t>(r.integer("edge_depth_px", 0, 32));
  v.group_depth_gap_m = r.number("group_depth_gap", 0.0, 100.0);
  v.max_range_m = static_cast<float>(r.number("max_range", 0.5, 50.0));
  {
    Reader d = r.child("depth_edges");
    v.depth_edges = d.boolean("enabled");
    v.depth_smooth_px = static_cast<std::uint32_t>(d.integer("smooth_px", 1, 63));
    if (v.depth_smooth_px % 2 == 0) d.fail("smooth_px", "expected an odd number of columns");
    v.depth_jump_m = d.number("jump", 0.0, 10.0);
    v.depth_jump_per_m2 = d.number("jump_per_m2", 0.0, 1.0);
    v.depth_merge_px = d.number("merge_px", 0.0, 100.0);
    d.finish();
  }
  c.ring_frames = static_cast<std::uint32_t>(r.integer("ring_frames", 1, 64));
  c.rule_set = r.has("rule");
  if (c.rule_set) {
    (void)perception::parse_stair_rule(r.choice("rule", {"both", "positive", "negative", "margin"}),
                                       c.rule);
  }
  c.margin = r.number_or("margin", 0.0, -100.0, 100.0);
  c.confirm_frames = static_cast<std::uint32_t>(r.integer("confirm_frames", 1, 1000));
  r.finish();
}

ParamsConfig read_params(const std::string& file) {
  Reader top(load_file(file), file, "");
  ParamsConfig p;
  p.file = file;
  {
    Reader s = top.child("scheduler");
    p.base_tick_us = s.integer("base_tick_us", 100, 1'000'000);
    // The task table's group periods must be whole numbers of base ticks.
    for (const GroupRow& g : kGroupTable) {
      if (g.period_us % p.base_tick_us != 0) {
        std::string periods;
        for (const GroupRow& h : kGroupTable) {
          periods += (periods.empty() ? "" : ", ") + std::string(h.name) + " " +
                     std::to_string(h.period_us);
        }
        s.fail("base_tick_us", "expected a divisor of every rate-group period (" + periods +
                                   " us), got " + std::to_string(p.base_tick_us));
      }
    }
    Reader rt = s.child("realtime");
    p.lock_memory = rt.boolean("lock_memory");
    p.sched_fifo = rt.boolean("sched_fifo");
    rt.finish();
    Reader g = s.child("groups");
    for (const GroupRow& row : kGroupTable) {
      const char* name = row.name;
      Reader one = g.child(name);
      GroupConfig gc;
      gc.name = name;
      gc.priority = static_cast<int>(one.integer("priority", 1, 99));
      gc.cpu = static_cast<int>(one.integer("cpu", -1, 1023));
      one.finish();
      p.groups.push_back(gc);
    }
    g.finish();
    s.finish();
  }
  {
    Reader pr = top.child("perception");
    Reader ring = pr.child("point_ring");
    auto& pt = p.streaming.point_ring;
    pt.seconds = ring.number("seconds", 1.0, 3600.0);
    pt.points_per_scan = static_cast<std::uint32_t>(ring.integer("points_per_scan", 1, 1'000'000));
    pt.scans_per_second = ring.number("scans_per_second", 0.1, 1000.0);
    if (pt.capacity() > 200'000'000ULL || pt.capacity() == 0) {
      ring.fail("seconds",
                "expected a ring of at most 200 M points, got " + std::to_string(pt.capacity()));
    }
    ring.finish();
    {
      Reader sg = pr.child("static_grid");
      p.streaming.static_nodes = static_cast<std::uint32_t>(sg.integer("max_nodes", 1, 50'000'000));
      p.streaming.static_grid = read_grid(sg, 5e7);
      perception::PointCodec codec;
      if (!codec.init(p.streaming.static_grid)) {
        sg.fail("voxel",
                "expected an extent whose points pack into 63 bits at voxel / 512 "
                "precision (fewer cells or a larger voxel)");
      }
    }
    {
      Reader rg = pr.child("rolling_grid");
      p.streaming.rolling_nodes =
          static_cast<std::uint32_t>(rg.integer("max_nodes", 1, 10'000'000));
      p.streaming.rolling_grid = read_grid(rg, 1e7);
      const perception::GridExtent& g = p.streaming.rolling_grid;
      if (g.cells(0) < 4 || g.cells(1) < 4 || g.cells(2) > 64) {
        rg.fail("voxel", "expected at least 4 cells in x and y and at most 64 in z");
      }
    }
    p.streaming.alpha = pr.number("alpha", 0.5, 0.99);
    p.streaming.chunk_overlap = pr.number("chunk_overlap", 0.1, 50.0);
    {
      const perception::GridExtent& g = p.streaming.rolling_grid;
      const double bound = (1.0 - p.streaming.alpha) * (g.max[0] - g.min[0]);
      if (p.streaming.chunk_overlap > bound + 1e-9) {
        pr.fail("chunk_overlap", "expected at most (1 - alpha) x the rolling grid's x size (" +
                                     fmt_num(bound) + " m), so a chunk move is one bounded roll");
      }
    }
    {
      Reader mm = pr.child("min_motion");
      auto gate = [&](const char* key) {
        Reader one = mm.child(key);
        perception::MotionGate gm;
        gm.translation = one.number("translation", 0.0, 10.0);
        gm.rotation = one.number("rotation_deg", 0.0, 180.0) * M_PI / 180.0;
        one.finish();
        return gm;
      };
      p.streaming.scanner_gate = gate("scanner");
      p.streaming.lidar_gate = gate("spinning_lidar");
      mm.finish();
    }
    {
      Reader cs = pr.child("chunk_step");
      p.streaming.chunk_step.max_refill_points =
          static_cast<std::uint64_t>(cs.integer("max_refill_points", 1000, 100'000'000));
      p.streaming.chunk_step.max_fits =
          static_cast<std::uint32_t>(cs.integer("max_fits", 10, 10'000'000));
      cs.finish();
    }
    {
      Reader pl = pr.child("planes");
      perception::PlaneParams& pp = p.streaming.planes;
      const auto radii = pl.numbers<perception::PlaneParams::kRadii>("radii", 0.01, 5.0);
      for (int i = 0; i < perception::PlaneParams::kRadii; ++i) {
        pp.radii[i] = radii[static_cast<std::size_t>(i)];
        if (i > 0 && pp.radii[i] <= pp.radii[i - 1]) {
          pl.fail("radii", "expected radii in increasing order");
        }
      }
      const double v = p.streaming.rolling_grid.voxel;
      if (pp.radii[0] < 1.5 * v - 1e-9 || pp.radii[perception::PlaneParams::kRadii - 1] > 8.5 * v) {
        pl.fail("radii", "expected radii from 1.5 to 8.5 rolling-grid voxels (" + fmt_num(1.5 * v) +
                             " to " + fmt_num(8.5 * v) + " m)");
      }
      pp.min_points = static_cast<std::uint32_t>(pl.integer("min_points", 3, 100000));
      pp.max_curvature = pl.number("max_curvature", 0.0, 1.0 / 3.0);
      pp.min_spread = pl.number("min_spread", 0.0, 1.0);
      pp.vertical_deg = pl.number("vertical_deg", 0.0, 45.0);
      pp.horizontal_deg = pl.number("horizontal_deg", 0.0, 45.0);
      pp.voxel_max_curvature = pl.number("voxel_max_curvature", 0.0, 1.0 / 3.0);
      pp.voxel_min_spread = pl.number("voxel_min_spread", 0.0, 1.0);
      pl.finish();
    }
    p.streaming.flush_after_still = pr.number("flush_after_still", 0.1, 600.0);
    {
      Reader st = pr.child("structures");
      read_structures(st, p.structures);
      // The detector sees only what the rolling grid holds.
      const double z_hi = p.streaming.rolling_grid.max[2];
      const double z_lo = p.streaming.rolling_grid.min[2];
      const std::string inside = "expected a height inside the rolling grid (" + fmt_num(z_lo) +
                                 " to " + fmt_num(z_hi) + " m)";
      if (p.structures.door_wall_height > z_hi || p.structures.door_wall_height <= z_lo) {
        st.fail("doors.wall_height", inside);
      }
      if (p.structures.floor_max_z <= z_lo || p.structures.floor_max_z >= z_hi) {
        st.fail("floor_max_z", inside);
      }
    }
    {
      Reader sv = pr.child("stair_vision");
      read_stair_vision(sv, file, p.stair_vision);
    }
    pr.finish();
  }
  {
    Reader nv = top.child("navigation");
    read_navigation(nv, p.navigation);
    nv.finish();
  }
  {
    Reader rep = top.child("report");
    p.progress_period_s = rep.number("progress_period", 0.1, 3600.0);
    rep.finish();
  }
  top.finish();
  return p;
}

std::array<double, 2> read_xy(const Reader& r, const YAML::Node& n, const std::string& key) {
  double x = 0, y = 0;
  if (!n.IsSequence() || n.size() != 2 || !YAML::convert<double>::decode(n[0], x) ||
      !YAML::convert<double>::decode(n[1], y) || !std::isfinite(x) || !std::isfinite(y)) {
    r.fail(key, "expected a point [x, y] in metres, got " + describe(n));
  }
  return {x, y};
}

// A list of mappings, each handed to fn(Reader&, index); every key of each is checked.
template <typename Fn>
void each(Reader& parent, const char* key, std::size_t max_len, Fn fn) {
  if (!parent.has(key)) {
    parent.mark(key);
    return;
  }
  const YAML::Node seq = parent.sequence(key, 0, max_len);
  for (std::size_t i = 0; i < seq.size(); ++i) {
    Reader r = parent.element(seq, key, i);
    fn(r, i);
    r.finish();
  }
}

constexpr double kWorldMax = 1e4;  // m, coordinates
constexpr double kTwoPi = 2.0 * M_PI;

WorldConfig read_world(const std::string& file) {
  Reader top(load_file(file), file, "");
  WorldConfig w;
  hal::sim::WorldSpec& ws = w.spec;
  w.file = file;
  ws.name = top.string("name");
  ws.ceiling = top.number_or("ceiling", -1.0, 0.5, 100.0);
  each(top, "walls", 4096, [&](Reader& r, std::size_t) {
    hal::sim::WallSpec wall;
    const auto a = r.numbers<2>("a", -kWorldMax, kWorldMax);
    const auto b = r.numbers<2>("b", -kWorldMax, kWorldMax);
    std::copy(a.begin(), a.end(), wall.a);
    std::copy(b.begin(), b.end(), wall.b);
    wall.height = r.number("height", 0.05, 100.0);
    wall.thickness = r.number("thickness", 0.01, 5.0);
    if (std::hypot(b[0] - a[0], b[1] - a[1]) < 1e-3)
      r.fail("b", "expected a point distinct from a");
    ws.walls.push_back(wall);
  });
  if (ws.walls.empty()) top.fail("walls", "expected at least one wall");
  each(top, "doors", 4096, [&](Reader& r, std::size_t) {
    hal::sim::DoorSpec d;
    const auto c = r.numbers<2>("center", -kWorldMax, kWorldMax);
    std::copy(c.begin(), c.end(), d.center);
    d.yaw = r.number("yaw", -kTwoPi, kTwoPi);
    d.width = r.number("width", 0.3, 20.0);
    d.height = r.number("height", 0.5, 100.0);
    ws.doors.push_back(d);
  });
  each(top, "recesses", 4096, [&](Reader& r, std::size_t) {
    hal::sim::RecessSpec d;
    const auto c = r.numbers<2>("center", -kWorldMax, kWorldMax);
    std::copy(c.begin(), c.end(), d.center);
    d.yaw = r.number("yaw", -kTwoPi, kTwoPi);
    d.width = r.number("width", 0.1, 20.0);
    d.depth = r.number("depth", 0.01, 2.0);
    d.height = r.number("height", 0.1, 100.0);
    ws.recesses.push_back(d);
  });
  each(top, "stairs", 256, [&](Reader& r, std::size_t) {
    hal::sim::StairSpec st;
    const auto b = r.numbers<2>("base", -kWorldMax, kWorldMax);
    std::copy(b.begin(), b.end(), st.base);
    st.yaw = r.number("yaw", -kTwoPi, kTwoPi);
    st.steps = static_cast<int>(r.integer("steps", 1, 100));
    st.rise = r.number("rise", 0.01, 1.0);
    st.run = r.number("run", 0.05, 2.0);
    st.width = r.number("width", 0.2, 20.0);
    ws.stairs.push_back(st);
  });
  each(top, "boxes", 4096, [&](Reader& r, std::size_t) {
    hal::sim::BoxSpec bx;
    const auto c = r.numbers<3>("center", -kWorldMax, kWorldMax);
    const auto sz = r.numbers<3>("size", 0.01, 1000.0);
    std::copy(c.begin(), c.end(), bx.center);
    std::copy(sz.begin(), sz.end(), bx.size);
    bx.yaw = r.number("yaw", -kTwoPi, kTwoPi);
    if (bx.center[2] - 0.5 * bx.size[2] < -1e-9) {
      r.fail("center", "expected a box standing on or above the floor (center z >= size z / 2)");
    }
    ws.boxes.push_back(bx);
  });
  Reader robot = top.child("robot");
  {
    Reader s = robot.child("start");
    w.start.x = s.number("x", -kWorldMax, kWorldMax);
    w.start.y = s.number("y", -kWorldMax, kWorldMax);
    w.start.yaw = s.number("yaw", -kTwoPi, kTwoPi);
    s.finish();
  }
  for (const char* key : {"route", "goals"}) {
    auto& out = std::string(key) == "route" ? w.route : w.goals;
    if (!robot.has(key)) {
      robot.mark(key);
      continue;
    }
    const YAML::Node seq = robot.sequence(key, 0, 10000);
    for (std::size_t i = 0; i < seq.size(); ++i) {
      out.push_back(read_xy(robot, seq[i], std::string(key) + "[" + std::to_string(i) + "]"));
    }
  }
  robot.finish();
  top.finish();
  const hal::sim::SpecError e = hal::sim::validate(ws);
  if (!e.ok()) throw ConfigError(file + ": " + e.key + ": " + e.what);
  return w;
}

FaultConfig read_fault(Reader& r, const RobotConfig& robot) {
  FaultConfig f;
  const std::string kind = r.choice(
      "kind", {"sensor_dropout", "nan_ranges", "pose_jump", "can_bus_off", "heartbeat_loss",
               "estop_press", "estop_release", "command_silence", "reenable"});
  f.at = r.number("at", 0.0, 1e6);
  auto sensor = [&](bool ranges_only) {
    std::vector<const char*> names;
    if (robot.coronal_lidar) names.push_back("coronal_lidar");
    if (robot.horizontal_lidar) names.push_back("horizontal_lidar");
    if (robot.spinning_lidar) names.push_back("spinning_lidar");
    if (!ranges_only && robot.rgbd) names.push_back("rgbd");
    if (!ranges_only) names.push_back("imu");
    std::string v = r.has("sensor") ? r.string("sensor") : (r.mark("sensor"), std::string());
    std::string list;
    for (const char* n : names) {
      if (v == n) return v;
      list += (list.empty() ? "" : ", ") + std::string(n);
    }
    r.fail("sensor", "expected one of the robot's " + std::string(ranges_only ? "range " : "") +
                         "sensors: " + list + ", got '" + v + "'");
  };
  if (kind == "sensor_dropout" || kind == "nan_ranges") {
    f.kind = kind == "sensor_dropout" ? FaultKind::kSensorDropout : FaultKind::kNanRanges;
    f.sensor = sensor(f.kind == FaultKind::kNanRanges);
    f.duration = r.number("duration", 0.001, 1e5);
  } else if (kind == "pose_jump") {
    f.kind = FaultKind::kPoseJump;
    const auto j = r.numbers<3>("jump", -100.0, 100.0);
    std::copy(j.begin(), j.end(), f.jump);
  } else if (kind == "can_bus_off") {
    f.kind = FaultKind::kCanBusOff;
    f.duration = r.number("duration", 0.001, 1e5);
  } else if (kind == "heartbeat_loss") {
    f.kind = FaultKind::kHeartbeatLoss;
    const auto node = r.integer("node", 1, 127);
    const auto& l = robot.drives.left;
    const auto& rr = robot.drives.right;
    if (std::find(l.begin(), l.end(), node) == l.end() &&
        std::find(rr.begin(), rr.end(), node) == rr.end()) {
      r.fail("node",
             "expected the node id of one of the robot's drives, got " + std::to_string(node));
    }
    f.node = static_cast<std::uint8_t>(node);
    f.duration = r.number("duration", 0.001, 1e5);
  } else if (kind == "command_silence") {
    f.kind = FaultKind::kCommandSilence;
    f.duration = r.number("duration", 0.001, 1e5);
  } else if (kind == "reenable") {
    f.kind = FaultKind::kReenable;
  } else {
    f.kind = kind == "estop_press" ? FaultKind::kEstopPress : FaultKind::kEstopRelease;
  }
  return f;
}

}  // namespace

const char* fault_name(FaultKind k) {
  switch (k) {
    case FaultKind::kSensorDropout:
      return "sensor_dropout";
    case FaultKind::kNanRanges:
      return "nan_ranges";
    case FaultKind::kPoseJump:
      return "pose_jump";
    case FaultKind::kCanBusOff:
      return "can_bus_off";
    case FaultKind::kHeartbeatLoss:
      return "heartbeat_loss";
    case FaultKind::kEstopPress:
      return "estop_press";
    case FaultKind::kEstopRelease:
      return "estop_release";
    case FaultKind::kCommandSilence:
      return "command_silence";
    case FaultKind::kReenable:
      return "reenable";
  }
  return "?";
}

RobotConfig load_robot(const std::string& path) {
  return read_robot(path);
}

WorldConfig load_world(const std::string& path) {
  return read_world(path);
}

ParamsConfig load_params(const std::string& path) {
  return read_params(path);
}

MissionConfig load_mission(const std::string& path, const std::string& world_override) {
  Reader top(load_file(path), path, "");
  Reader m = top.child("mission");
  top.finish();
  MissionConfig mc;
  mc.file = path;
  mc.name = m.string("name");
  const std::string robot = resolve(path, m.string("robot"));
  const std::string params = resolve(path, m.string("parameters"));
  const std::string world_key =
      m.has("world") ? resolve(path, m.string("world")) : (m.mark("world"), std::string());
  const std::string world = world_override.empty() ? world_key : world_override;
  mc.has_world = !world.empty();
  // The real robot: where it starts in its map frame, and the area its maps cover.
  if (m.has("start")) {
    if (mc.has_world) m.fail("start", "expected no start with a world (the world's robot.start)");
    const auto st = m.numbers<3>("start", -1e4, 1e4);
    mc.start = {st[0], st[1], st[2]};
  } else {
    m.mark("start");
    mc.start = {0.0, 0.0, 0.0};
  }
  if (m.has("area")) {
    if (mc.has_world) m.fail("area", "expected no area with a world (the world's extent is used)");
    const auto a = m.numbers<4>("area", -1e4, 1e4);
    if (a[2] - a[0] < 2.0 || a[3] - a[1] < 2.0 || (a[2] - a[0]) * (a[3] - a[1]) > 250000.0) {
      m.fail("area",
             "expected [min_x, min_y, max_x, max_y] at least 2 m each way, at most "
             "250000 m^2");
    }
    if (mc.start.x <= a[0] || mc.start.x >= a[2] || mc.start.y <= a[1] || mc.start.y >= a[3]) {
      m.fail("area", "expected the start inside the area");
    }
    for (int i = 0; i < 4; ++i) mc.area[i] = a[static_cast<std::size_t>(i)];
  } else {
    m.mark("area");
  }
  mc.duration_s = m.number("duration", 0.01, 1e6);
  mc.seed =
      static_cast<std::uint64_t>(m.integer("seed", 0, std::numeric_limits<std::int64_t>::max()));
  mc.speed = m.number("speed", 0.01, 5.0);
  if (m.has("navigate")) {
    mc.navigate = m.choice("navigate", {"goals", "route"}) == std::string("route")
                      ? MissionConfig::Navigate::kRoute
                      : MissionConfig::Navigate::kGoals;
  } else {
    m.mark("navigate");
  }
  if (m.has("map")) {
    mc.map_file = resolve(path, m.string("map"));
  } else {
    m.mark("map");
  }
  std::vector<std::array<double, 2>> goals;
  const bool own_goals = m.has("goals");
  if (own_goals) {
    const YAML::Node seq = m.sequence("goals", 1, 1000);
    for (std::size_t i = 0; i < seq.size(); ++i) {
      goals.push_back(read_xy(m, seq[i], "goals[" + std::to_string(i) + "]"));
    }
  } else {
    m.mark("goals");
  }
  mc.robot = read_robot(robot);
  if (mc.speed > mc.robot.base.limits.max_linear) {
    m.fail("speed", "expected at most the robot's max_speed (" +
                        fmt_num(mc.robot.base.limits.max_linear) + " m/s), got " +
                        fmt_num(mc.speed));
  }
  each(m, "faults", 1000,
       [&](Reader& r, std::size_t) { mc.faults.push_back(read_fault(r, mc.robot)); });
  m.finish();
  mc.params = read_params(params);
  if (!mc.has_world) {
    // The real robot: goals from the mission (none is fine: `strider ctl goal`), no route.
    if (mc.navigate != MissionConfig::Navigate::kGoals) {
      throw ConfigError(path +
                        ": mission.navigate: expected goals on a robot without a world "
                        "(a route is a world's)");
    }
    if (!mc.faults.empty()) {
      throw ConfigError(path +
                        ": mission.faults: expected none on a robot without a world "
                        "(faults are injected into simulated devices)");
    }
    mc.world.goals = goals;
    mc.world.start = mc.start;
    return mc;
  }
  mc.world = read_world(world);
  if (own_goals) mc.world.goals = goals;
  if (mc.navigate == MissionConfig::Navigate::kGoals && mc.world.goals.empty()) {
    throw ConfigError(world +
                      ": robot.goals: expected at least one goal (the mission navigates "
                      "to goals; set mission.navigate: route to follow the route)");
  }

  // The robot must start clear of the world's solids.
  core::Arena arena("config");
  hal::sim::SimWorld sim;
  if (!sim.init(arena, mc.world.spec)) throw ConfigError(world + ": cannot build the world");
  std::size_t hit = 0;
  const core::Pose2& s = mc.world.start;
  if (sim.collides({s.x, s.y, s.yaw, 0.5 * mc.robot.base.length, 0.5 * mc.robot.base.width},
                   mc.robot.sim.collision_height, &hit)) {
    const hal::sim::Solid& so = sim.solid(hit);
    const char* what = so.kind == hal::sim::Surface::kStair    ? "stairs"
                       : so.kind == hal::sim::Surface::kBox    ? "boxes"
                       : so.kind == hal::sim::Surface::kRecess ? "recesses"
                                                               : "walls";
    throw ConfigError(world + ": robot.start: expected a start pose where the robot's footprint (" +
                      fmt_num(mc.robot.base.length) + " x " + fmt_num(mc.robot.base.width) +
                      " m) is clear, it overlaps " + what + "[" + std::to_string(so.item) + "]");
  }
  return mc;
}

}  // namespace strider::app
