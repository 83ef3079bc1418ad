#include "map_cli.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "map_io.hpp"
#include "strider/app/config.hpp"
#include "strider/core/arena.hpp"
#include "strider/perception/keyframe_file.hpp"

namespace strider::app {

namespace {

constexpr const char* kMapUsage =
    "usage: strider map --keyframes FILE --out DIR [--params PARAMS.yaml]\n"
    "                   [--without REFINEMENT[,REFINEMENT...]] [--resolution M]\n"
    "\n"
    "Builds an occupancy grid by ray casting from a keyframe file (poses with map points, as a\n"
    "visual SLAM system exports them; format in docs/navigation.md). Each keyframe is one sweep\n"
    "from its position; each batch of loop-closure corrections rebuilds the counters from every\n"
    "stored keyframe. Writes DIR/occupancy.pgm, .yaml (map_server) and .png, and prints\n"
    "  map keyframes=N points=N rebuilds=N width=N height=N free=N occupied=N unknown=N\n"
    "\n"
    "  --params FILE     the mapping parameters (navigation.mapping) of a parameter file;\n"
    "                    default: the built-in defaults, the same as config/default.yaml\n"
    "  --without LIST    switch refinements off: local_counters, visit_threshold, height,\n"
    "                    slope, smoothing, canny\n"
    "  --resolution M    cell size in metres (default: the parameters')\n";

int map_usage(std::FILE* err, const std::string& what) {
  std::fprintf(err, "strider map: %s (see `strider map --help`)\n", what.c_str());
  return 2;
}

}  // namespace

int cmd_map(int argc, const char* const* argv, std::FILE* out, std::FILE* err) {
  std::string keyframes, out_dir, params, without;
  double resolution = 0.0;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    const char* v = i + 1 < argc ? argv[i + 1] : nullptr;
    if (a == "--help" || a == "-h") {
      std::fputs(kMapUsage, out);
      return 0;
    }
    if (v == nullptr) return map_usage(err, a + " needs a value");
    ++i;
    if (a == "--keyframes") {
      keyframes = v;
    } else if (a == "--out") {
      out_dir = v;
    } else if (a == "--params") {
      params = v;
    } else if (a == "--without") {
      without = v;
    } else if (a == "--resolution") {
      char* end = nullptr;
      resolution = std::strtod(v, &end);
      if (end == v || *end != '\0' || !(resolution >= 0.005 && resolution <= 1.0)) {
        return map_usage(err, "--resolution needs a number of metres in [0.005, 1]");
      }
    } else {
      return map_usage(err, "unknown option '" + a + "'");
    }
  }
  if (keyframes.empty() || out_dir.empty()) {
    return map_usage(err, "--keyframes FILE and --out DIR are required");
  }
  perception::OccupancyParams p;
  if (!params.empty()) {
    try {
      p = load_params(params).navigation.mapping;
    } catch (const ConfigError& e) {
      std::fprintf(err, "strider: %s\n", e.what());
      return 2;
    }
  }
  if (resolution > 0.0) p.resolution = resolution;
  std::stringstream list(without);
  for (std::string item; std::getline(list, item, ',');) {
    if (item == "local_counters") {
      p.local_counters = false;
    } else if (item == "visit_threshold") {
      p.use_visit_threshold = false;
    } else if (item == "height") {
      p.height_threshold = false;
    } else if (item == "slope") {
      p.slope_threshold = false;
    } else if (item == "smoothing") {
      p.smoothing = false;
    } else if (item == "canny") {
      p.canny = false;
    } else {
      return map_usage(err, "--without: unknown refinement '" + item + "'");
    }
  }
  std::ifstream in(keyframes);
  if (!in) {
    std::fprintf(err, "strider: %s: cannot read\n", keyframes.c_str());
    return 2;
  }
  std::stringstream text;
  text << in.rdbuf();
  perception::KeyframeFile kf;
  std::string error;
  if (!perception::parse_keyframes(text.str(), keyframes, kf, error)) {
    std::fprintf(err, "strider: %s\n", error.c_str());
    return 2;
  }
  // The map covers every keyframe and every point below max_height, with a margin.
  double x0 = 1e18, y0 = 1e18, x1 = -1e18, y1 = -1e18;
  auto cover = [&](double x, double y) {
    x0 = std::min(x0, x);
    y0 = std::min(y0, y);
    x1 = std::max(x1, x);
    y1 = std::max(y1, y);
  };
  for (const perception::KeyframeRecord& k : kf.keyframes) {
    cover(k.pose.t.x, k.pose.t.y);
    for (const perception::KeyframePoint& q : k.points) {
      const core::Vec3 w = k.pose.apply({q.x, q.y, q.z});
      if (std::hypot(w.x - k.pose.t.x, w.y - k.pose.t.y) <= p.max_range) cover(w.x, w.y);
    }
    // Corrections may move keyframes: cover where they go too.
  }
  for (const perception::KeyframeFile::Step& s : kf.steps) {
    for (const perception::KeyframePose& c : s.corrections) cover(c.pose.t.x, c.pose.t.y);
  }
  const double margin = 1.0;  // m around what the keyframes see
  p.origin_x = std::floor((x0 - margin) / p.resolution) * p.resolution;
  p.origin_y = std::floor((y0 - margin) / p.resolution) * p.resolution;
  p.nx = static_cast<int>(std::ceil((x1 + margin - p.origin_x) / p.resolution));
  p.ny = static_cast<int>(std::ceil((y1 + margin - p.origin_y) / p.resolution));
  if (static_cast<double>(p.nx) * p.ny > 4e8) {
    std::fprintf(err, "strider: %s: the map would be %d x %d cells; too large\n", keyframes.c_str(),
                 p.nx, p.ny);
    return 2;
  }
  p.max_keyframes = kf.keyframes.size();
  p.max_keyframe_points = kf.points;
  core::Arena arena("map");
  perception::OccupancyMapper mapper;
  if (!mapper.init(arena, p)) {
    std::fprintf(err, "strider: cannot allocate a %d x %d map\n", p.nx, p.ny);
    return 1;
  }
  for (const perception::KeyframeFile::Step& s : kf.steps) {
    if (s.is_batch) {
      if (!mapper.correct_keyframes(s.corrections.data(), s.corrections.size())) {
        std::fprintf(err, "strider: %s: a correction names an unknown keyframe\n",
                     keyframes.c_str());
        return 2;
      }
      continue;
    }
    const perception::KeyframeRecord& k = kf.keyframes[s.keyframe];
    if (!mapper.add_keyframe(k.id, k.pose, k.points.data(), k.points.size())) {
      std::fprintf(err, "strider: keyframe store full\n");
      return 1;
    }
  }
  (void)mapper.compute(true);
  std::filesystem::create_directories(out_dir);
  ErrorText werr;
  if (!write_map_server(mapper, out_dir, "occupancy", werr)) {
    std::fprintf(err, "strider: %s\n", werr.text);
    return 1;
  }
  std::size_t counts[3] = {0, 0, 0};
  for (int j = 0; j < p.ny; ++j) {
    for (int i = 0; i < p.nx; ++i) {
      const std::uint8_t t = mapper.at(i, j);
      ++counts[t == perception::kMapFree ? 0 : t == perception::kMapOccupied ? 1 : 2];
    }
  }
  std::fprintf(out,
               "map keyframes=%zu points=%zu rebuilds=%llu width=%d height=%d free=%zu "
               "occupied=%zu unknown=%zu\n",
               kf.keyframes.size(), kf.points, static_cast<unsigned long long>(mapper.rebuilds()),
               p.nx, p.ny, counts[0], counts[1], counts[2]);
  return 0;
}

}  // namespace strider::app
