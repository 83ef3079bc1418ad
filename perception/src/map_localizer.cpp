#include "strider/perception/map_localizer.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace strider::perception {

void trinary_to_codes(const std::uint8_t* trinary, int width, int height, std::uint8_t occupied,
                      std::uint8_t free, std::uint8_t* codes) {
  const auto w = static_cast<std::size_t>(width);
  const std::uint8_t top = probability_code(kMaxProbability);
  const std::uint8_t half = probability_code(0.5F);
  const std::uint8_t low = probability_code(kMinProbability);
  for (std::size_t i = 0; i < w * static_cast<std::size_t>(height); ++i) {
    codes[i] = trinary[i] == occupied ? top : trinary[i] == free ? low : 0;
  }
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      if (trinary[static_cast<std::size_t>(y) * w + static_cast<std::size_t>(x)] != occupied)
        continue;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = x + dx, ny = y + dy;
          if (nx < 0 || ny < 0 || nx >= width || ny >= height) continue;
          std::uint8_t& c = codes[static_cast<std::size_t>(ny) * w + static_cast<std::size_t>(nx)];
          c = std::max(c, half);
        }
      }
    }
  }
}

bool MapLocalizer::init(const LocalizerParams& p, const GridView& map) {
  p_ = p;
  if (map.empty()) return false;
  const std::size_t cells =
      static_cast<std::size_t>(map.width) * static_cast<std::size_t>(map.height);
  auto* copy = arena_.allocate<std::uint8_t>(cells);
  points_ = arena_.allocate<Point2f>(p.max_points);
  sparse_ = arena_.allocate<Point2f>(p.max_points);
  if (copy == nullptr || points_ == nullptr || sparse_ == nullptr) return false;
  std::memcpy(copy, map.cells, cells);
  map_ = map;
  map_.cells = copy;
  const int pad = (1 << (p.global_depth - 1)) - 1;
  const std::size_t level =
      static_cast<std::size_t>(map.width + pad) * static_cast<std::size_t>(map.height + pad);
  MatcherLimits tl;
  tl.max_points = p.track_points;
  tl.max_angles = 2001;
  tl.max_candidates = 16;
  MatcherLimits gl;
  gl.max_points = p.global_points;
  gl.max_angles = 4001;
  const double diag = std::hypot(map.width, map.height) / (1 << (p.global_depth - 1)) + 2.0;
  gl.max_candidates = static_cast<std::size_t>(gl.max_angles * diag * diag);
  const bool ok = pyramid_.init(arena_, level, p.global_depth) && pyramid_.build(map_) &&
                  track_.init(arena_, tl) && global_.init(arena_, gl);
  arena_.seal();
  return ok;
}

bool MapLocalizer::global_search(std::size_t n, const core::Pose2& odom_pose) {
  ++counters_.global_searches;
  // The whole map, every heading: centred on the map, the window reaching every corner.
  const double half_w = 0.5 * map_.width * map_.resolution,
               half_h = 0.5 * map_.height * map_.resolution;
  const core::Pose2 centre{map_.origin_x + half_w, map_.origin_y + half_h, 0.0};
  SearchWindow w;
  w.linear = std::max(half_w, half_h);
  w.angular = 3.14159265358979323846;
  w.step_range = 10.0;
  std::size_t m = 0;
  const std::size_t stride = std::max<std::size_t>(1, n / p_.global_points);
  for (std::size_t i = 0; i < n && m < p_.global_points; i += stride) sparse_[m++] = points_[i];
  const SearchResult r = global_.search_bnb(pyramid_, sparse_, m, centre, w, p_.min_global_score);
  (void)odom_pose;
  if (!r.found) return false;
  const RefineResult rr =
      refine_pose(map_, points_, n, r.pose, r.pose, RefineWeights{1.0, 0.1, 0.1});
  if (!finite(rr.pose) || match_score(map_, points_, n, rr.pose) < p_.min_track_score) return false;
  pose_ = rr.pose;
  return true;
}

LocalizeResult MapLocalizer::add_scan(const LaserScan& scan) {
  ++counters_.scans;
  core::Pose2 motion{};
  if (scan.has_odom && finite(scan.odom)) {
    if (have_odom_) {
      motion = between(last_odom_, scan.odom);
      if (!finite(motion) || std::hypot(motion.x, motion.y) > p_.max_speed ||
          std::fabs(motion.yaw) > p_.max_turn_rate) {
        ++counters_.odom_jumps;
        motion = core::Pose2{};
      }
    }
    last_odom_ = scan.odom;
    have_odom_ = true;
  }
  std::size_t n = 0;
  const std::size_t count = std::min(scan.count, p_.max_points);
  for (std::size_t i = 0; i < count; ++i) {
    const float r = scan.ranges[i];
    if (!std::isfinite(r) || r < p_.min_range || r > p_.max_range ||
        (scan.no_return_range > 0.0 && r >= scan.no_return_range)) {
      continue;
    }
    const double a = scan.angle_min + static_cast<double>(i) * scan.angle_increment;
    points_[n++] = {static_cast<float>(scan.sensor_x + r * std::cos(a)),
                    static_cast<float>(r * std::sin(a))};
  }
  pose_ = compose(pose_, motion);
  LocalizeResult out{pose_, false, 0.0F};
  if (n < 20) {
    ++counters_.empty_scans;
    out.localized = localized_;
    return out;
  }
  if (!localized_) {
    // Lost: the global search every few scans (it takes a good part of a second on a
    // building-sized map); odometry carries the pose in between.
    if (lost_scans_++ % static_cast<std::uint64_t>(p_.global_every) == 0 &&
        global_search(n, scan.odom)) {
      lost_scans_ = 0;
      localized_ = true;
      bad_run_ = 0;
      ++counters_.relocalisations;
    }
    out.pose = pose_;
    out.localized = localized_;
    out.score = localized_ ? match_score(map_, points_, n, pose_) : 0.0F;
    return out;
  }
  TrackOptions o;
  o.window = p_.track_window;
  o.weights = p_.track_weights;
  const TrackResult t = track_scan(track_, map_, points_, n, pose_, o);
  out.score = t.score;
  if (finite(t.pose) && out.score >= p_.min_track_score) {
    pose_ = t.pose;
    bad_run_ = 0;
    ++counters_.tracked;
  } else {
    ++counters_.bad_fits;
    if (++bad_run_ >= p_.lost_after) localized_ = false;  // the next scan searches the map
  }
  out.pose = pose_;
  out.localized = localized_;
  return out;
}

}  // namespace strider::perception
