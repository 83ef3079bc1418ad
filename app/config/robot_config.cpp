#include "config_reader.hpp"

#include <algorithm>
#include <limits>

#include "strider/hal/linux/usb.hpp"

namespace strider::app {

namespace config_detail {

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

}  // namespace config_detail

RobotConfig load_robot(const std::string& path) {
  return config_detail::read_robot(path);
}

}  // namespace strider::app
