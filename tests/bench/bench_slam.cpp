// 2D SLAM figures (issue 22) on a real benchmark log, one core, as fast as it runs:
//   * ms per scan in all (matching, insertion, loop-closure search, optimisation) and of the
//     real-time part alone (add_scan);
//   * the Freiburg metric against the log's reference relations;
//   * the real-time matcher on 1081-beam (Hokuyo UTM-30LX, 270 degrees) synthetic scans;
//   * the prior-map global search as the robot runs it (background slices, cut as
//     search_slicing cuts it) on this run's own map, from the log's 1000th scan.
//   build/host/tests/bench/strider_bench_slam [--carmen FILE.clf --relations FILE]
// Defaults to ../shared/data/slam/mit-csail.*. The last line is machine-readable.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "carmen_log.hpp"
#include "slam_cli.hpp"
#include "strider/perception/map_localizer.hpp"
#include "strider/perception/occupancy_map.hpp"
#include "strider/perception/slam2d.hpp"

namespace {

using namespace strider;
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// A corridor crossing with rooms: 1081 beams over 270 degrees, the robot driving through it.
double hokuyo_matcher_ms() {
  perception::SlamParams p;
  p.max_nodes = 2000;
  p.loop_closure = false;
  auto slam = std::make_unique<perception::Slam2D>();
  if (!slam->init(p)) return -1.0;
  struct Seg {
    double x0, y0, x1, y1;
  };
  const Seg world[] = {{-20, -1.5, 20, -1.5}, {-20, 1.5, -2, 1.5},  {2, 1.5, 20, 1.5},
                       {-2, 1.5, -2, 15},     {2, 1.5, 2, 15},      {-20, -1.5, -20, 1.5},
                       {20, -1.5, 20, 1.5},   {-8, -1.5, -8, -1.0}, {9, 1.5, 9, 1.0},
                       {-2, 15, 2, 15},       {5, -1.5, 5.5, -1.2}};
  const std::size_t n = 1081;
  const double amin = -0.75 * M_PI, inc = 1.5 * M_PI / 1080.0;
  std::vector<float> r(n);
  double total = 0.0;
  int counted = 0;
  core::Pose2 truth{-15.0, 0.0, 0.0};
  for (int k = 0; k < 600; ++k) {
    truth.x = -15.0 + 0.025 * k;  // 1 m/s at 40 Hz
    for (std::size_t i = 0; i < n; ++i) {
      const double a = truth.yaw + amin + static_cast<double>(i) * inc;
      const double dx = std::cos(a), dy = std::sin(a);
      double best = 1e9;
      for (const Seg& s : world) {
        const double ex = s.x1 - s.x0, ey = s.y1 - s.y0, den = dx * ey - dy * ex;
        if (std::fabs(den) < 1e-12) continue;
        const double t = ((s.x0 - truth.x) * ey - (s.y0 - truth.y) * ex) / den;
        const double u = ((s.x0 - truth.x) * dy - (s.y0 - truth.y) * dx) / den;
        if (t > 0.0 && u >= 0.0 && u <= 1.0) best = std::min(best, t);
      }
      r[i] = best < 30.0 ? static_cast<float>(best) : 60.0F;
    }
    perception::LaserScan s;
    s.stamp = static_cast<core::TimeNs>(k) * 25'000'000 + 1;
    s.ranges = r.data();
    s.count = n;
    s.angle_min = amin;
    s.angle_increment = inc;
    s.no_return_range = 60.0;
    s.odom = {truth.x * 1.01, 0.0, 0.0};
    s.has_odom = true;
    const auto t0 = Clock::now();
    (void)slam->add_scan(s);
    const double ms = ms_since(t0);
    if (k >= 10) {
      total += ms;
      ++counted;
    }
  }
  return total / counted;
}

// The global search of a lost robot on the run's own map, sliced as the robot slices it: the
// slices' worst and mean CPU time, how many, and how far the found pose lies from the SLAM's.
struct SliceFigures {
  int width = 0, height = 0, sectors = 0, per_slice = 0, slices = 0;
  double max_ms = 0.0, mean_ms = 0.0, off_m = -1.0;
};
SliceFigures prior_search_slices(const perception::Slam2D& slam, const app::CarmenScan& scan,
                                 const core::Pose2& slam_pose, std::size_t max_beams) {
  SliceFigures f;
  perception::Slam2D::MapImage info{};
  const std::vector<std::uint8_t> cells = app::trinary_map(slam, info);
  if (cells.empty()) return f;
  std::vector<std::uint8_t> codes(cells.size());
  perception::LocalizerParams lp;
  lp.max_points = max_beams;
  lp.search_in_background = true;
  perception::trinary_to_codes(cells.data(), info.width, info.height, perception::kMapOccupied,
                               perception::kMapFree, info.resolution, lp.field_sigma, codes.data());
  const perception::GridView view{codes.data(),    info.width,    info.height,
                                  info.resolution, info.origin_x, info.origin_y};
  const perception::SearchSlicing cut = perception::search_slicing(view);
  lp.global_sectors = cut.sectors;
  auto loc = std::make_unique<perception::MapLocalizer>();
  if (!loc->init(lp, view)) return f;
  (void)loc->add_scan(app::to_laser_scan(scan));
  double total = 0.0;
  while (loc->searching()) {
    const auto t0 = Clock::now();
    (void)loc->search_step(cut.per_slice);
    const double ms = ms_since(t0);
    total += ms;
    f.max_ms = std::max(f.max_ms, ms);
    ++f.slices;
  }
  f.width = info.width;
  f.height = info.height;
  f.sectors = cut.sectors;
  f.per_slice = cut.per_slice;
  f.mean_ms = f.slices > 0 ? total / f.slices : 0.0;
  if (loc->localized()) {
    f.off_m = std::hypot(loc->pose().x - slam_pose.x, loc->pose().y - slam_pose.y);
  }
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  std::string log_file = std::string(STRIDER_SOURCE_DIR) + "/../shared/data/slam/mit-csail.clf";
  std::string rel_file =
      std::string(STRIDER_SOURCE_DIR) + "/../shared/data/slam/mit-csail.relations";
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--carmen") == 0 && i + 1 < argc) {
      log_file = argv[++i];
    } else if (std::strcmp(argv[i], "--relations") == 0 && i + 1 < argc) {
      rel_file = argv[++i];
    } else {
      std::fprintf(stderr, "usage: strider_bench_slam [--carmen FILE.clf --relations FILE]\n");
      return 2;
    }
  }
  std::ifstream in(log_file, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "strider_bench_slam: cannot read %s\n", log_file.c_str());
    return 2;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  app::CarmenLog log;
  std::string why;
  if (!app::parse_carmen(ss.str(), log, why)) {
    std::fprintf(stderr, "strider_bench_slam: %s: %s\n", log_file.c_str(), why.c_str());
    return 2;
  }
  std::size_t max_beams = 8;
  for (const app::CarmenScan& c : log.scans) max_beams = std::max(max_beams, c.ranges.size());
  const perception::SlamParams p = app::log_slam_params(log.scans.size(), max_beams);
  auto slam = std::make_unique<perception::Slam2D>();
  if (!slam->init(p)) return 2;
  std::vector<perception::ScanResult> res(log.scans.size());
  double realtime_ms = 0.0;
  const auto t0 = Clock::now();
  for (std::size_t i = 0; i < log.scans.size(); ++i) {
    const app::CarmenScan& c = log.scans[i];
    const perception::LaserScan s = app::to_laser_scan(c);
    const auto t1 = Clock::now();
    res[i] = slam->add_scan(s);
    realtime_ms += ms_since(t1);
    (void)slam->run_background(false);
  }
  (void)slam->run_background(true);
  const double total_ms = ms_since(t0);
  std::vector<app::StampedPose> traj;
  for (std::size_t i = 0; i < res.size(); ++i)
    traj.push_back({log.scans[i].stamp, slam->pose_of(res[i])});
  std::vector<app::Relation> rel;
  if (!app::read_relations(rel_file, rel, why)) {
    std::fprintf(stderr, "strider_bench_slam: %s\n", why.c_str());
    return 2;
  }
  const app::SlamEval ev = app::evaluate_relations(traj, rel);
  const double hokuyo = hokuyo_matcher_ms();
  const double n = static_cast<double>(log.scans.size());
  std::printf("log %s: %zu scans, %zu relations (%zu unmatched)\n", log_file.c_str(),
              log.scans.size(), rel.size(), ev.unmatched);
  std::printf("all:   trans %.4f +- %.4f m, rot %.3f +- %.3f deg (%zu)\n", ev.all.trans_mean,
              ev.all.trans_std, ev.all.rot_mean_deg, ev.all.rot_std_deg, ev.all.count);
  std::printf("short: trans %.4f m, rot %.3f deg (%zu); long: trans %.4f m, rot %.3f deg (%zu)\n",
              ev.short_ones.trans_mean, ev.short_ones.rot_mean_deg, ev.short_ones.count,
              ev.long_ones.trans_mean, ev.long_ones.rot_mean_deg, ev.long_ones.count);
  std::printf(
      "time:  %.3f ms per scan in all, %.3f real-time (add_scan); hokuyo 1081-beam add_scan %.3f "
      "ms\n",
      total_ms / n, realtime_ms / n, hokuyo);
  if (log.scans.size() > 1000) {
    const SliceFigures sf =
        prior_search_slices(*slam, log.scans[1000], slam->pose_of(res[1000]), max_beams);
    std::printf(
        "prior-map search (%d x %d cells, %d sectors, %d per slice): %d slices, %.2f ms mean, "
        "%.2f ms worst; found %.3f m from the SLAM's pose (-1: not found)\n",
        sf.width, sf.height, sf.sectors, sf.per_slice, sf.slices, sf.mean_ms, sf.max_ms, sf.off_m);
  }
  const perception::SlamCounters& sc = slam->counters();
  std::printf(
      "graph: %llu nodes, %llu optimisations, factor peak %llu entries (%.1f MB; %llu "
      "refused for want of capacity)\n",
      static_cast<unsigned long long>(sc.nodes), static_cast<unsigned long long>(sc.optimisations),
      static_cast<unsigned long long>(sc.factor_peak), static_cast<double>(sc.factor_peak) * 12e-6,
      static_cast<unsigned long long>(sc.factor_full));
  std::printf(
      "bench slam scans=%zu ms_per_scan=%.3f realtime_ms_per_scan=%.3f hokuyo1081_ms=%.3f "
      "trans_m=%.4f rot_deg=%.3f loop_closures=%llu\n",
      log.scans.size(), total_ms / n, realtime_ms / n, hokuyo, ev.all.trans_mean,
      ev.all.rot_mean_deg, static_cast<unsigned long long>(slam->counters().loop_closures));
  return 0;
}
