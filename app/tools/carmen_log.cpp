#include "carmen_log.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

namespace strider::app {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr std::size_t kMaxBeams = 8192;

// Whitespace-separated fields of one line, in place.
class Fields {
 public:
  explicit Fields(std::string_view line) : line_(line) {}
  bool next(std::string_view& f) {
    while (pos_ < line_.size() &&
           (line_[pos_] == ' ' || line_[pos_] == '\t' || line_[pos_] == '\r'))
      ++pos_;
    if (pos_ >= line_.size()) return false;
    const std::size_t start = pos_;
    while (pos_ < line_.size() && line_[pos_] != ' ' && line_[pos_] != '\t' && line_[pos_] != '\r')
      ++pos_;
    f = line_.substr(start, pos_ - start);
    return true;
  }
  bool number(double& v) {
    std::string_view f;
    if (!next(f)) return false;
    const char* b = f.data();
    const char* e = f.data() + f.size();
    if (*b == '+') ++b;
    const auto r = std::from_chars(b, e, v);
    return r.ec == std::errc() && r.ptr == e;
  }
  bool count(std::size_t& n) {
    double v = 0.0;
    if (!number(v) || !(v >= 0.0) || v > static_cast<double>(kMaxBeams) || v != std::floor(v))
      return false;
    n = static_cast<std::size_t>(v);
    return true;
  }

 private:
  std::string_view line_;
  std::size_t pos_ = 0;
};

bool fail(std::string& error, std::size_t line, const char* what) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "line %zu: %s", line, what);
  error = buf;
  return false;
}

bool finite_all(std::initializer_list<double> v) {
  for (double x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

// FLASER n r1..rn x y theta odom_x odom_y odom_theta ipc_timestamp hostname logger_timestamp
bool parse_flaser(Fields& f, CarmenScan& s, std::size_t line, std::string& error) {
  std::size_t n = 0;
  if (!f.count(n) || n < 2) return fail(error, line, "FLASER: expected the beam count (2 to 8192)");
  s.ranges.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    double r = 0.0;
    if (!f.number(r)) return fail(error, line, "FLASER: expected as many ranges as the beam count");
    s.ranges[i] = static_cast<float>(r);
  }
  double x, y, t;
  if (!f.number(x) || !f.number(y) || !f.number(t) || !f.number(s.odom_x) || !f.number(s.odom_y) ||
      !f.number(s.odom_theta) || !f.number(s.stamp)) {
    return fail(
        error, line,
        "FLASER: expected x y theta odom_x odom_y odom_theta ipc_timestamp after the ranges");
  }
  if (!finite_all({s.odom_x, s.odom_y, s.odom_theta, s.stamp})) {
    return fail(error, line, "FLASER: odometry and timestamp must be finite");
  }
  // 180 degrees: 181 / 361 beams end on +90, 180 / 360 stop one step short.
  s.angle_min = -kPi / 2.0;
  s.angle_increment =
      (n % 2 == 1) ? kPi / static_cast<double>(n - 1) : kPi / static_cast<double>(n);
  s.max_range = 81.9;  // SICK LMS: 81.91 m is no return
  return true;
}

// ROBOTLASER1 type start_angle fov resolution max_range accuracy remission_mode n r1..rn
//   m rem1..remm laser_x laser_y laser_theta robot_x robot_y robot_theta tv rv fwd side turn
//   ipc_timestamp hostname logger_timestamp
bool parse_robotlaser(Fields& f, CarmenScan& s, std::size_t line, std::string& error) {
  double type, start, fov, res, max_range, accuracy, mode;
  if (!f.number(type) || !f.number(start) || !f.number(fov) || !f.number(res) ||
      !f.number(max_range) || !f.number(accuracy) || !f.number(mode) ||
      !finite_all({start, fov, res, max_range})) {
    return fail(error, line,
                "ROBOTLASER1: expected type start_angle fov resolution max_range accuracy mode");
  }
  std::size_t n = 0;
  if (!f.count(n) || n < 2)
    return fail(error, line, "ROBOTLASER1: expected the beam count (2 to 8192)");
  s.ranges.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    double r = 0.0;
    if (!f.number(r))
      return fail(error, line, "ROBOTLASER1: expected as many ranges as the beam count");
    s.ranges[i] = static_cast<float>(r);
  }
  std::size_t m = 0;
  if (!f.count(m)) return fail(error, line, "ROBOTLASER1: expected the remission count");
  for (std::size_t i = 0; i < m; ++i) {
    double r = 0.0;
    if (!f.number(r))
      return fail(error, line, "ROBOTLASER1: expected as many remissions as their count");
  }
  double lx, ly, lt, tv, rv, fwd, side, turn;
  if (!f.number(lx) || !f.number(ly) || !f.number(lt) || !f.number(s.odom_x) ||
      !f.number(s.odom_y) || !f.number(s.odom_theta) || !f.number(tv) || !f.number(rv) ||
      !f.number(fwd) || !f.number(side) || !f.number(turn) || !f.number(s.stamp)) {
    return fail(error, line,
                "ROBOTLASER1: expected the laser and robot poses, velocities and ipc_timestamp");
  }
  if (!finite_all({lx, ly, lt, s.odom_x, s.odom_y, s.odom_theta, s.stamp})) {
    return fail(error, line, "ROBOTLASER1: poses and timestamp must be finite");
  }
  const double c = std::cos(s.odom_theta), sn = std::sin(s.odom_theta);
  s.laser_x = c * (lx - s.odom_x) + sn * (ly - s.odom_y);  // the lidar's offset along the robot's x
  s.angle_min = start;
  s.angle_increment = res;
  s.max_range = max_range;
  return true;
}

}  // namespace

perception::SlamParams log_slam_params(std::size_t scans, std::size_t max_beams) {
  perception::SlamParams p;
  p.max_nodes = scans + 2;
  p.max_points = std::max<std::size_t>(max_beams, 8);
  p.local_weights.translation = 3.0;
  p.local_weights.rotation = 0.0;
  return p;
}

perception::LaserScan to_laser_scan(const CarmenScan& s, double sensor_x) {
  perception::LaserScan scan;
  scan.stamp = std::isfinite(s.stamp) && std::fabs(s.stamp) < 9e9
                   ? static_cast<core::TimeNs>(std::llround(s.stamp * 1e9))
                   : 0;
  scan.ranges = s.ranges.data();
  scan.count = s.ranges.size();
  scan.angle_min = std::isfinite(s.angle_min) ? s.angle_min : 0.0;
  scan.angle_increment = std::isfinite(s.angle_increment) ? s.angle_increment : 0.0;
  scan.no_return_range = s.max_range;
  const double own = std::isfinite(s.laser_x) && std::fabs(s.laser_x) < 5.0 ? s.laser_x : 0.0;
  scan.sensor_x = sensor_x < -100.0 ? own : sensor_x;
  scan.odom = {s.odom_x, s.odom_y, s.odom_theta};
  scan.has_odom = true;
  return scan;
}

bool parse_carmen(std::string_view text, CarmenLog& out, std::string& error) {
  out = CarmenLog{};
  std::size_t line_no = 0, pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    Fields f(line);
    std::string_view kind;
    if (!f.next(kind) || kind[0] == '#') continue;
    if (kind == "FLASER" || kind == "ROBOTLASER1") {
      CarmenScan s;
      const bool ok = kind == "FLASER" ? parse_flaser(f, s, line_no, error)
                                       : parse_robotlaser(f, s, line_no, error);
      if (!ok) return false;
      out.scans.push_back(std::move(s));
    } else if (kind == "ODOM") {
      double x, y, t, tv, rv, acc, stamp;
      if (!f.number(x) || !f.number(y) || !f.number(t) || !f.number(tv) || !f.number(rv) ||
          !f.number(acc) || !f.number(stamp) || !finite_all({x, y, t, stamp})) {
        return fail(error, line_no, "ODOM: expected x y theta tv rv accel ipc_timestamp (finite)");
      }
      ++out.odom_lines;
    } else {
      ++out.skipped_lines;  // PARAM, SYNC, TRUEPOS, RAWLASER..., other sensors
    }
  }
  if (out.scans.empty()) {
    error = "no FLASER or ROBOTLASER1 line";
    return false;
  }
  return true;
}

}  // namespace strider::app
