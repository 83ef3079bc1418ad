#include "slam_cli.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string_view>

#include "carmen_log.hpp"
#include "map_io.hpp"
#include "run_cli.hpp"
#include "strider/app/runtime.hpp"
#include "strider/perception/map_localizer.hpp"
#include "strider/perception/slam2d.hpp"

namespace strider::app {

namespace {

constexpr const char* kSlamUsage =
    "usage: strider slam --carmen FILE.clf --out DIR [--laser-offset X] [--set KEY=VALUE]\n"
    "                    [--map MAP.yaml] [--from-scan N]\n"
    "\n"
    "Runs the 2D SLAM estimator (docs/localization.md) on a CARMEN log's FLASER / ROBOTLASER1\n"
    "scans and their odometry, as fast as it can. Writes DIR/trajectory.txt (one line per scan:\n"
    "ipc_timestamp x y theta), DIR/map.pgm, map.yaml and map.png, and prints last\n"
    "  slam scans=N ms_per_scan=X loop_closures=K\n"
    "--map MAP.yaml: localize on a prior map (map_server, e.g. an earlier run's map.yaml)\n"
    "instead of mapping: a global search over the whole map and every heading finds the start,\n"
    "the scans are tracked on the map, and a lost track searches globally again; prints a\n"
    "  localize localized=.. tracked=.. bad_fits=.. global_searches=.. relocalisations=..\n"
    "line before the last. --from-scan N starts the log at its N-th scan (another start).\n"
    "--set KEY=VALUE: an estimator parameter (SlamParams, docs/localization.md), repeatable.\n"
    "--laser-offset: the lidar X m ahead of the robot's origin (default 0, or the log's own).\n"
    "Exit code 2 for a malformed log (its line number and why) or unwritable output.\n";

constexpr const char* kEvalSlamUsage =
    "usage: strider eval slam --relations FILE --trajectory FILE\n"
    "\n"
    "The Freiburg SLAM benchmark metric: for each relation 't1 t2 x y z roll pitch yaw' the\n"
    "estimated motion between the trajectory's poses at t1 and t2 (nearest within 1 ms) is\n"
    "compared with it. Prints the mean and standard deviation of the translational (m) and\n"
    "absolute rotational (deg) error, over all relations and the short (<= 2 s) and long ones:\n"
    "  slam-eval relations=N trans_m=.. trans_std_m=.. rot_deg=.. rot_std_deg=.. ...\n";

bool read_file(const std::string& path, std::string& text) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream ss;
  ss << in.rdbuf();
  text = ss.str();
  return true;
}

// The estimator's knobs by name (--set key=value), for experiments on a log.
bool set_param(perception::SlamParams& p, std::string_view kv) {
  const std::size_t eq = kv.find('=');
  if (eq == std::string_view::npos) return false;
  const std::string key(kv.substr(0, eq)), value(kv.substr(eq + 1));
  char* end = nullptr;
  const double v = std::strtod(value.c_str(), &end);
  if (end == value.c_str() || *end != '\0' || !std::isfinite(v)) return false;
  struct Knob {
    const char* name;
    double* d;
    float* f;
    int* i;
    bool* b;
    std::size_t* z = nullptr;
  };
  const Knob knobs[] = {
      {"resolution", &p.resolution, nullptr, nullptr, nullptr},
      {"max_range", &p.max_range, nullptr, nullptr, nullptr},
      {"point_spacing", &p.point_spacing, nullptr, nullptr, nullptr},
      {"scans_per_submap", nullptr, nullptr, &p.scans_per_submap, nullptr},
      {"correlative_search", nullptr, nullptr, nullptr, &p.correlative_search},
      {"local_linear", &p.local_window.linear, nullptr, nullptr, nullptr},
      {"local_angular", &p.local_window.angular, nullptr, nullptr, nullptr},
      {"local_step_range", &p.local_window.step_range, nullptr, nullptr, nullptr},
      {"local_search_points", nullptr, nullptr, nullptr, nullptr, &p.local_search_points},
      {"loop_step_range", &p.loop_window.step_range, nullptr, nullptr, nullptr},
      {"loop_points", nullptr, nullptr, nullptr, nullptr, &p.loop_points},
      {"loop_depth", nullptr, nullptr, &p.loop_depth, nullptr},
      {"local_translation_weight", &p.local_weights.translation, nullptr, nullptr, nullptr},
      {"local_rotation_weight", &p.local_weights.rotation, nullptr, nullptr, nullptr},
      {"node_distance", &p.node_distance, nullptr, nullptr, nullptr},
      {"node_angle", &p.node_angle, nullptr, nullptr, nullptr},
      {"loop_closure", nullptr, nullptr, nullptr, &p.loop_closure},
      {"loop_distance", &p.loop_distance, nullptr, nullptr, nullptr},
      {"loop_linear", &p.loop_window.linear, nullptr, nullptr, nullptr},
      {"loop_angular", &p.loop_window.angular, nullptr, nullptr, nullptr},
      {"loop_min_score", nullptr, &p.loop_min_score, nullptr, nullptr},
      {"loop_batch", nullptr, nullptr, &p.loop_batch, nullptr},
      {"loop_stride", nullptr, nullptr, &p.loop_stride, nullptr},
      {"loop_sigma_translation", &p.loop_sigma_translation, nullptr, nullptr, nullptr},
      {"loop_sigma_rotation", &p.loop_sigma_rotation, nullptr, nullptr, nullptr},
      {"local_sigma_translation", &p.local_sigma_translation, nullptr, nullptr, nullptr},
      {"local_sigma_rotation", &p.local_sigma_rotation, nullptr, nullptr, nullptr},
      {"odometry_disagreement", nullptr, &p.odometry_disagreement, nullptr, nullptr},
      {"huber_scale", &p.huber_scale, nullptr, nullptr, nullptr},
      {"optimize_every", nullptr, nullptr, &p.optimize_every, nullptr},
      {"odometry_stall_max", &p.odometry_stall_max, nullptr, nullptr, nullptr},
  };
  for (const Knob& k : knobs) {
    if (key != k.name) continue;
    if (k.d != nullptr) *k.d = v;
    if (k.f != nullptr) *k.f = static_cast<float>(v);
    if (k.i != nullptr) *k.i = static_cast<int>(v);
    if (k.b != nullptr) *k.b = v != 0.0;
    if (k.z != nullptr) *k.z = v >= 1.0 ? static_cast<std::size_t>(v) : 1;
    return true;
  }
  return false;
}

bool write_trinary(const std::string& dir, const perception::Slam2D& slam, ErrorText& error) {
  perception::Slam2D::MapImage info{};
  const std::vector<std::uint8_t> cells = trinary_map(slam, info);
  if (cells.empty()) {
    error.set("no map to write");
    return false;
  }
  return write_map_server_cells(cells.data(), info.width, info.height, info.resolution,
                                info.origin_x, info.origin_y, dir, "map", error);
}

bool write_trajectory(const std::string& path, const CarmenLog& log,
                      const std::vector<core::Pose2>& poses) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return false;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    std::fprintf(f, "%.6f %.6f %.6f %.6f\n", log.scans[i].stamp, poses[i].x, poses[i].y,
                 poses[i].yaw);
  }
  return std::fclose(f) == 0;
}

// --map: localization on a prior map instead of SLAM.
int localize_on_map(const CarmenLog& log, const std::string& map_file, const std::string& out_dir,
                    double sensor_x, std::size_t max_beams, std::FILE* out, std::FILE* err) {
  LoadedMap map;
  ErrorText error;
  if (!load_map_server(map_file, map, error)) {
    std::fprintf(err, "strider slam: %s\n", error.text);
    return 2;
  }
  std::vector<std::uint8_t> codes(map.cells.size());
  perception::LocalizerParams params;
  perception::trinary_to_codes(map.cells.data(), map.nx, map.ny, perception::kMapOccupied,
                               perception::kMapFree, map.resolution, params.field_sigma,
                               codes.data());
  const perception::GridView view{codes.data(),   map.nx,       map.ny,
                                  map.resolution, map.origin_x, map.origin_y};
  params.max_points = std::max<std::size_t>(max_beams, 8);
  auto loc = std::make_unique<perception::MapLocalizer>();
  if (!loc->init(params, view)) {
    std::fprintf(err, "strider slam: %s: cannot size the localizer for this map\n",
                 map_file.c_str());
    return 2;
  }
  std::vector<core::Pose2> poses(log.scans.size());
  std::size_t localized = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < log.scans.size(); ++i) {
    const perception::LocalizeResult r = loc->add_scan(to_laser_scan(log.scans[i], sensor_x));
    poses[i] = r.pose;
    localized += r.localized ? 1 : 0;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string traj = out_dir + "/trajectory.txt";
  if (!write_trajectory(traj, log, poses)) {
    std::fprintf(err, "strider slam: cannot write %s\n", traj.c_str());
    return 2;
  }
  const perception::LocalizerCounters& c = loc->counters();
  std::fprintf(out,
               "localize localized=%zu tracked=%llu bad_fits=%llu global_searches=%llu "
               "relocalisations=%llu ambiguous=%llu empty=%llu odom_jumps=%llu\n",
               localized, static_cast<unsigned long long>(c.tracked),
               static_cast<unsigned long long>(c.bad_fits),
               static_cast<unsigned long long>(c.global_searches),
               static_cast<unsigned long long>(c.relocalisations),
               static_cast<unsigned long long>(c.ambiguous_searches),
               static_cast<unsigned long long>(c.empty_scans),
               static_cast<unsigned long long>(c.odom_jumps));
  std::fprintf(out, "slam scans=%zu ms_per_scan=%.3f loop_closures=0\n", log.scans.size(),
               1000.0 * seconds / static_cast<double>(log.scans.size()));
  return localized == 0 ? 2 : 0;
}

}  // namespace

std::vector<std::uint8_t> trinary_map(const perception::Slam2D& slam,
                                      perception::Slam2D::MapImage& info) {
  info = slam.map_extent(0.05);
  const std::size_t n =
      static_cast<std::size_t>(info.width) * static_cast<std::size_t>(info.height);
  std::vector<std::int8_t> prob(n);
  if (n > 0) slam.render(info, prob.data(), n);
  std::vector<std::uint8_t> cells(n);
  for (std::size_t i = 0; i < n; ++i) {
    cells[i] = prob[i] < 0     ? perception::kMapUnknown
               : prob[i] >= 65 ? perception::kMapOccupied
               : prob[i] <= 19 ? perception::kMapFree
                               : perception::kMapUnknown;
  }
  return cells;
}

int cmd_slam(int argc, const char* const* argv, std::FILE* out, std::FILE* err) {
  std::string log_file, out_dir, map_file;
  long from_scan = 0;
  double laser_offset = 0.0;
  bool offset_given = false;
  std::vector<std::string> sets;
  for (int i = 0; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (is_help(a)) {
      std::fputs(kSlamUsage, out);
      return 0;
    }
    if ((a == "--carmen" || a == "--out" || a == "--laser-offset" || a == "--set" || a == "--map" ||
         a == "--from-scan") &&
        i + 1 < argc) {
      if (a == "--map") {
        map_file = argv[++i];
      } else if (a == "--from-scan") {
        char* end = nullptr;
        from_scan = std::strtol(argv[++i], &end, 10);
        if (end == argv[i] || *end != '\0' || from_scan < 0) {
          return usage_error(err, "slam", "--from-scan expects a scan index >= 0");
        }
      } else if (a == "--set") {
        sets.emplace_back(argv[++i]);
      } else if (a == "--carmen") {
        log_file = argv[++i];
      } else if (a == "--out") {
        out_dir = argv[++i];
      } else {
        char* end = nullptr;
        laser_offset = std::strtod(argv[++i], &end);
        if (end == argv[i] || *end != '\0' || !std::isfinite(laser_offset) ||
            std::fabs(laser_offset) > 5.0) {
          return usage_error(err, "slam", "--laser-offset expects metres in [-5, 5]");
        }
        offset_given = true;
      }
    } else {
      return usage_error(err, "slam", "unknown or incomplete option '" + std::string(a) + "'");
    }
  }
  if (log_file.empty() || out_dir.empty()) {
    return usage_error(err, "slam", "--carmen FILE.clf and --out DIR are required");
  }
  std::string text;
  if (!read_file(log_file, text)) {
    std::fprintf(err, "strider slam: cannot read %s\n", log_file.c_str());
    return 2;
  }
  CarmenLog log;
  std::string why;
  if (!parse_carmen(text, log, why)) {
    std::fprintf(err, "strider slam: %s: %s\n", log_file.c_str(), why.c_str());
    return 2;
  }
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  std::size_t max_beams = 0;
  for (const CarmenScan& s : log.scans) max_beams = std::max(max_beams, s.ranges.size());
  if (static_cast<std::size_t>(from_scan) >= log.scans.size()) {
    return usage_error(err, "slam", "--from-scan is past the log's last scan");
  }
  log.scans.erase(log.scans.begin(), log.scans.begin() + from_scan);
  if (!map_file.empty()) {
    return localize_on_map(log, map_file, out_dir, offset_given ? laser_offset : -1000.0, max_beams,
                           out, err);
  }
  auto slam = std::make_unique<perception::Slam2D>();
  perception::SlamParams params = log_slam_params(log.scans.size(), max_beams);
  for (const std::string& kv : sets) {
    if (!set_param(params, kv))
      return usage_error(err, "slam", "--set: unknown key or bad value '" + kv + "'");
  }
  if (const char* why_params = perception::check_slam_params(params); why_params[0] != '\0') {
    return usage_error(err, "slam", std::string("--set: ") + why_params);
  }
  if (!slam->init(params)) {
    std::fprintf(err, "strider slam: cannot size the estimator for %zu scans\n", log.scans.size());
    return 2;
  }
  std::vector<perception::ScanResult> results(log.scans.size());
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < log.scans.size(); ++i) {
    const CarmenScan& s = log.scans[i];
    const perception::LaserScan scan = to_laser_scan(s, offset_given ? laser_offset : -1000.0);
    results[i] = slam->add_scan(scan);
    (void)slam->run_background(false);
  }
  (void)slam->run_background(true);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string traj = out_dir + "/trajectory.txt";
  std::vector<core::Pose2> poses(results.size());
  for (std::size_t i = 0; i < results.size(); ++i) poses[i] = slam->pose_of(results[i]);
  if (!write_trajectory(traj, log, poses)) {
    std::fprintf(err, "strider slam: cannot write %s\n", traj.c_str());
    return 2;
  }
  ErrorText error;
  if (!write_trinary(out_dir, *slam, error)) {
    std::fprintf(err, "strider slam: %s\n", error.text);
    return 2;
  }
  const perception::SlamCounters& c = slam->counters();
  std::fprintf(
      out,
      "slam matched=%llu rejected=%llu empty=%llu invalid_readings=%llu time_backwards=%llu "
      "odom_jumps=%llu odom_catch_ups=%llu nodes=%llu submaps=%llu loop_searches=%llu "
      "precomputed=%llu "
      "optimisations=%llu "
      "memory_mb=%.1f\n",
      static_cast<unsigned long long>(c.matched),
      static_cast<unsigned long long>(c.rejected_matches),
      static_cast<unsigned long long>(c.empty_scans),
      static_cast<unsigned long long>(c.invalid_readings),
      static_cast<unsigned long long>(c.time_backwards),
      static_cast<unsigned long long>(c.odom_jumps),
      static_cast<unsigned long long>(c.odom_catch_ups), static_cast<unsigned long long>(c.nodes),
      static_cast<unsigned long long>(c.submaps), static_cast<unsigned long long>(c.loop_searches),
      static_cast<unsigned long long>(c.precompute_misses),
      static_cast<unsigned long long>(c.optimisations),
      static_cast<double>(slam->arena_bytes()) / 1048576.0);
  std::fprintf(out, "slam scans=%zu ms_per_scan=%.3f loop_closures=%llu\n", log.scans.size(),
               1000.0 * seconds / static_cast<double>(log.scans.size()),
               static_cast<unsigned long long>(c.loop_closures));
  return 0;
}

namespace {

// Lines of `fields` finite numbers ('#' comments and blank lines skipped).
template <class Take>
bool read_numbers(const std::string& file, std::size_t fields, std::string& error, Take&& take) {
  std::ifstream in(file);
  if (!in) {
    error = "cannot read " + file;
    return false;
  }
  std::string line;
  std::size_t no = 0;
  while (std::getline(in, line)) {
    ++no;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    double v[8] = {};
    std::size_t k = 0;
    while (k < fields && ss >> v[k]) ++k;
    bool finite = true;
    for (std::size_t j = 0; j < k; ++j) finite = finite && std::isfinite(v[j]);
    if (k != fields || !finite) {
      error = file + ": line " + std::to_string(no) + ": expected " + std::to_string(fields) +
              " finite numbers";
      return false;
    }
    take(v);
  }
  return true;
}

}  // namespace

bool read_trajectory(const std::string& file, std::vector<StampedPose>& out, std::string& error) {
  return read_numbers(file, 4, error, [&](const double* v) {
    out.push_back({v[0], {v[1], v[2], v[3]}});
  });
}

bool read_relations(const std::string& file, std::vector<Relation>& out, std::string& error) {
  return read_numbers(file, 8, error, [&](const double* v) {
    out.push_back({v[0], v[1], {v[2], v[3], v[7]}});
  });
}

SlamEval evaluate_relations(const std::vector<StampedPose>& trajectory,
                            const std::vector<Relation>& relations) {
  std::vector<StampedPose> t = trajectory;
  std::stable_sort(t.begin(), t.end(),
                   [](const StampedPose& a, const StampedPose& b) { return a.stamp < b.stamp; });
  auto find = [&](double stamp, core::Pose2& p) {
    auto it = std::lower_bound(t.begin(), t.end(), stamp,
                               [](const StampedPose& a, double s) { return a.stamp < s; });
    double best = 1e-3 + 1e-9;
    bool found = false;
    for (auto k : {it, it == t.begin() ? it : it - 1}) {
      if (k == t.end()) continue;
      const double d = std::fabs(k->stamp - stamp);
      if (d <= best) {
        best = d;
        p = k->pose;
        found = true;
      }
    }
    return found;
  };
  SlamEval ev;
  struct Acc {
    double st = 0, st2 = 0, sr = 0, sr2 = 0;
    std::size_t n = 0;
    void add(double tr, double rot) {
      st += tr;
      st2 += tr * tr;
      sr += rot;
      sr2 += rot * rot;
      ++n;
    }
    ErrorStats stats() const {
      ErrorStats s;
      s.count = n;
      if (n == 0) return s;
      const double dn = static_cast<double>(n);
      s.trans_mean = st / dn;
      s.rot_mean_deg = sr / dn;
      s.trans_std = std::sqrt(std::max(0.0, st2 / dn - s.trans_mean * s.trans_mean));
      s.rot_std_deg = std::sqrt(std::max(0.0, sr2 / dn - s.rot_mean_deg * s.rot_mean_deg));
      return s;
    }
  } all, shorter, longer;
  for (const Relation& r : relations) {
    core::Pose2 a, b;
    if (!find(r.t1, a) || !find(r.t2, b)) {
      ++ev.unmatched;
      continue;
    }
    const core::Pose2 e = perception::between(r.relative, perception::between(a, b));
    const double tr = std::hypot(e.x, e.y);
    const double rot = std::fabs(core::wrap_angle(e.yaw)) * 180.0 / 3.14159265358979323846;
    all.add(tr, rot);
    (std::fabs(r.t2 - r.t1) <= 2.0 ? shorter : longer).add(tr, rot);
  }
  ev.all = all.stats();
  ev.short_ones = shorter.stats();
  ev.long_ones = longer.stats();
  return ev;
}

int cmd_eval_slam(int argc, const char* const* argv, std::FILE* out, std::FILE* err) {
  std::string rel_file, traj_file;
  for (int i = 0; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (is_help(a)) {
      std::fputs(kEvalSlamUsage, out);
      return 0;
    }
    if ((a == "--relations" || a == "--trajectory") && i + 1 < argc) {
      (a == "--relations" ? rel_file : traj_file) = argv[++i];
    } else {
      return usage_error(err, "eval slam", "unknown or incomplete option '" + std::string(a) + "'");
    }
  }
  if (rel_file.empty() || traj_file.empty()) {
    return usage_error(err, "eval slam", "--relations FILE and --trajectory FILE are required");
  }
  std::vector<StampedPose> trajectory;
  std::vector<Relation> relations;
  std::string why;
  if (!read_trajectory(traj_file, trajectory, why) || !read_relations(rel_file, relations, why)) {
    std::fprintf(err, "strider eval slam: %s\n", why.c_str());
    return 2;
  }
  const SlamEval ev = evaluate_relations(trajectory, relations);
  auto print = [&](const char* name, const ErrorStats& s) {
    std::fprintf(out, " %s=%zu %s_trans_m=%.4f %s_rot_deg=%.3f", name, s.count, name, s.trans_mean,
                 name, s.rot_mean_deg);
  };
  std::fprintf(out,
               "slam-eval relations=%zu unmatched=%zu trans_m=%.4f trans_std_m=%.4f rot_deg=%.3f "
               "rot_std_deg=%.3f",
               ev.all.count, ev.unmatched, ev.all.trans_mean, ev.all.trans_std, ev.all.rot_mean_deg,
               ev.all.rot_std_deg);
  print("short", ev.short_ones);
  print("long", ev.long_ones);
  std::fputc('\n', out);
  return ev.all.count == 0 ? 2 : 0;
}

}  // namespace strider::app
