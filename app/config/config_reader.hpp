#pragma once
// Private to the configuration loader: the strict YAML reader (every key read or marked, each
// error one line naming the file, the key path and the expectation) and the helpers the robot,
// parameter, world and mission files share.
#include <yaml-cpp/yaml.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "strider/app/config.hpp"

namespace strider::app::config_detail {

namespace fs = std::filesystem;

inline std::string fmt_num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

inline std::string describe(const YAML::Node& n) {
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

inline YAML::Node load_file(const std::string& path) {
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

inline std::string resolve(const std::string& base_file, const std::string& rel) {
  const fs::path p(rel);
  if (p.is_absolute()) return p.lexically_normal().string();
  return (fs::path(base_file).parent_path() / p).lexically_normal().string();
}

inline MountConfig read_mount(Reader& parent) {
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
inline std::string read_backend(Reader& r, bool wire = true) {
  if (!wire) return r.choice("backend", {"sim", "linux"});
  return r.choice("backend", {"sim", "wire", "linux"});
}

inline std::string optional_string(Reader& r, const char* key) {
  return r.has(key) ? r.string(key) : (r.mark(key), std::string());
}

inline std::array<double, 2> read_xy(const Reader& r, const YAML::Node& n, const std::string& key) {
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

// Each file kind's reader (robot_config.cpp, params_config.cpp, world_config.cpp).
RobotConfig read_robot(const std::string& file);
ParamsConfig read_params(const std::string& file);
WorldConfig read_world(const std::string& file);

}  // namespace strider::app::config_detail
