#include "strider/perception/map_localizer.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace strider::perception {

void trinary_to_codes(const std::uint8_t* trinary, int width, int height, std::uint8_t occupied,
                      std::uint8_t free, double resolution, double sigma, std::uint8_t* codes) {
  const auto w = static_cast<std::size_t>(width);
  const std::uint8_t top = probability_code(kMaxProbability);
  const std::uint8_t low = probability_code(kMinProbability);
  for (std::size_t i = 0; i < w * static_cast<std::size_t>(height); ++i) {
    codes[i] = trinary[i] == occupied ? top : trinary[i] == free ? low : 0;
  }
  // The likelihood field: around each wall cell the probability falls off with the distance
  // (a Gaussian of sigma), out to three sigma. A map made by SLAM has its walls a cell or two
  // off here and there; the true pose must still score above a look-alike place's.
  const int reach = std::max(1, static_cast<int>(std::ceil(3.0 * sigma / resolution)));
  std::uint8_t ring[16][16];  // by |dx|, |dy| (reach at most 15 cells)
  const int r = std::min(reach, 15);
  for (int dy = 0; dy <= r; ++dy) {
    for (int dx = 0; dx <= r; ++dx) {
      const double d = resolution * std::hypot(dx, dy);
      const double p = kMaxProbability * std::exp(-0.5 * d * d / (sigma * sigma));
      ring[dy][dx] = p > kMinProbability ? probability_code(static_cast<float>(p)) : 0;
    }
  }
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      if (trinary[static_cast<std::size_t>(y) * w + static_cast<std::size_t>(x)] != occupied)
        continue;
      for (int dy = -r; dy <= r; ++dy) {
        const int ny = y + dy;
        if (ny < 0 || ny >= height) continue;
        for (int dx = -r; dx <= r; ++dx) {
          const int nx = x + dx;
          if (nx < 0 || nx >= width) continue;
          std::uint8_t& c = codes[static_cast<std::size_t>(ny) * w + static_cast<std::size_t>(nx)];
          c = std::max(c, ring[std::abs(dy)][std::abs(dx)]);
        }
      }
    }
  }
}

SearchSlicing search_slicing(const GridView& map) {
  const double cells = static_cast<double>(map.width) * static_cast<double>(map.height);
  return cells > 0.6e6 ? SearchSlicing{64, 1} : SearchSlicing{32, 2};
}

bool MapLocalizer::init(const LocalizerParams& p, const GridView& map) {
  p_ = p;
  if (map.empty()) return false;
  const std::size_t cells =
      static_cast<std::size_t>(map.width) * static_cast<std::size_t>(map.height);
  auto* copy = arena_.allocate<std::uint8_t>(cells);
  points_ = arena_.allocate<Point2f>(p.max_points);
  sparse_ = arena_.allocate<Point2f>(p.max_points);
  snapshot_ = arena_.allocate<Point2f>(p.max_points);
  if (copy == nullptr || points_ == nullptr || sparse_ == nullptr || snapshot_ == nullptr) {
    return false;
  }
  if (p.global_sectors < 1 || p.global_sectors > kMaxSectors || p.hint_sectors < 1 ||
      p.hint_sectors > kMaxSectors || p.sectors_per_scan < 0 || p.global_every < 1) {
    return false;
  }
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

void MapLocalizer::search_sectors(int first, int last) {
  // The whole map, centred on it, the window reaching every corner, a sector of headings; or
  // the hint's window, its headings split as many ways.
  const double half_w = 0.5 * map_.width * map_.resolution,
               half_h = 0.5 * map_.height * map_.resolution;
  const double pi = 3.14159265358979323846;
  Search& q = search_;
  const bool hint = q.kind == SearchKind::kHint;
  const double sector =
      hint ? 2.0 * p_.hint_angular / p_.hint_sectors : 2.0 * pi / p_.global_sectors;
  const double first_heading = hint ? q.tracked.yaw - p_.hint_angular : -pi;
  for (int k = first; k < last; ++k) {
    const double heading = first_heading + (k + 0.5) * sector;
    const core::Pose2 centre =
        hint ? core::Pose2{q.tracked.x, q.tracked.y, heading}
             : core::Pose2{map_.origin_x + half_w, map_.origin_y + half_h, heading};
    SearchWindow w;
    w.linear = hint ? p_.hint_linear : std::max(half_w, half_h);
    w.angular = 0.5 * sector;
    w.step_range = 10.0;
    // Each sector's best is kept if it comes near the best so far: branch and bound prunes
    // by that, and the final choice (on every point of the scan) weighs the close ones. Near
    // an operator's pose a poorer fit is still taken (the operator has ruled out elsewhere).
    const float least = hint ? p_.min_track_score : p_.min_global_score;
    const float floor = q.best.found ? std::max(q.best.score - p_.rival_window, least) : least;
    const SearchResult r = global_.search_bnb(pyramid_, sparse_, q.sparse, centre, w, floor);
    sector_best_[k] = r;
    if (r.found && (!q.best.found || r.score > q.best.score)) q.best = r;
  }
}

bool MapLocalizer::finish_search() {
  ++counters_.global_searches;
  Search& q = search_;
  q.active = false;
  // The sectors' candidates near the top, refined and scored on the whole scan: the best, and
  // the best of those elsewhere (a look-alike place).
  core::Pose2 best{};
  float best_score = 0.0F, rival = 0.0F;
  bool found = false;
  core::Pose2 refined[kMaxSectors];
  float score[kMaxSectors];
  const int count = sectors();
  // The few best sectors only (a corridor has many alike): each refinement costs about as much
  // as a sector's search.
  int order[kMaxSectors];
  int candidates = 0;
  for (int k = 0; k < count; ++k) {
    score[k] = 0.0F;
    const SearchResult& r = sector_best_[k];
    if (r.found && r.score >= q.best.score - p_.rival_window) order[candidates++] = k;
  }
  const int refine_count = std::min(candidates, kMaxRefined);
  std::partial_sort(order, order + refine_count, order + candidates,
                    [&](int a, int b) { return sector_best_[a].score > sector_best_[b].score; });
  for (int i = 0; i < refine_count; ++i) {
    const int k = order[i];
    const SearchResult& r = sector_best_[k];
    const RefineResult rr =
        refine_pose(map_, snapshot_, q.n, r.pose, r.pose, RefineWeights{1.0, 0.1, 0.1});
    if (!finite(rr.pose)) continue;
    refined[k] = rr.pose;
    score[k] = match_score(map_, snapshot_, q.n, rr.pose);
    if (score[k] > best_score) {
      best_score = score[k];
      best = rr.pose;
      found = true;
    }
  }
  for (int k = 0; k < count; ++k) {
    if (score[k] > 0.0F && !near(refined[k], best)) rival = std::max(rival, score[k]);
  }
  const bool hint = q.kind == SearchKind::kHint, verify = q.kind == SearchKind::kCheck;
  if (!found || best_score < p_.min_track_score) {
    ++(hint ? counters_.refused_hints : counters_.failed_searches);
    return false;
  }
  const float tracked = verify ? match_score(map_, snapshot_, q.n, q.tracked) : 0.0F;
  if (hint) {
    ++counters_.operator_poses;  // the operator's word settles a look-alike
  } else if (rival > best_score - p_.ambiguity_margin) {
    // Two places fit about as well: neither is taken (a wrong one would send the robot
    // somewhere it is not); lost, the robot stays stopped and the next scan searches again.
    // A check whose look-alikes both fit clearly better than the tracked pose has shown that
    // pose wrong: the robot is lost.
    ++counters_.ambiguous_searches;
    if (verify && !near(q.tracked, best) && best_score >= tracked + p_.verify_margin) {
      localized_ = false;
      bad_run_ = 0;
    }
    return false;
  }
  if (verify) {
    // The tracked pose stands unless the map's best fits the same scan clearly better and
    // lies elsewhere (close by, tracking already has it), and still does on the newest scan:
    // one scan full of people or clutter can favour a pose a little way off along a corridor.
    if (near(q.tracked, best) || best_score < tracked + p_.verify_margin) return false;
    const core::Pose2 moved =
        compose(best, have_odom_ ? between(q.odom, last_odom_) : core::Pose2{});
    if (last_n_ < kMinPoints || match_score(map_, points_, last_n_, moved) <
                                    match_score(map_, points_, last_n_, pose_) + p_.verify_margin) {
      ++counters_.unconfirmed;
      return false;
    }
    ++counters_.corrections;
  }
  // Where the searched scan was taken, moved by what the odometry saw since.
  pose_ = compose(best, have_odom_ ? between(q.odom, last_odom_) : core::Pose2{});
  return true;
}

bool MapLocalizer::near(const core::Pose2& a, const core::Pose2& b) const {
  const core::Pose2 d = between(a, b);
  return std::hypot(d.x, d.y) <= p_.verify_distance &&
         std::fabs(core::wrap_angle(d.yaw)) <= p_.verify_angle;
}

void MapLocalizer::start_search(std::size_t n, SearchKind kind) {
  std::copy(points_, points_ + n, snapshot_);
  search_ = Search{
      true,          kind, false, 0, n, 0, last_odom_, kind == SearchKind::kHint ? hint_ : pose_,
      SearchResult{}};
  // Branch and bound's points, once for the whole search: every global_points-th of the scan.
  const std::size_t stride = std::max<std::size_t>(1, n / p_.global_points);
  std::size_t m = 0;
  for (std::size_t i = 0; i < n && m < p_.global_points; i += stride) sparse_[m++] = snapshot_[i];
  search_.sparse = m;
  if (kind == SearchKind::kCheck) ++counters_.verifications;
}

bool MapLocalizer::search_step(int max_sectors) {
  return search_.active && max_sectors > 0 && continue_search(max_sectors);
}

bool MapLocalizer::continue_search(int max_sectors) {
  Search& q = search_;
  const int count = sectors();
  if (q.next_sector < count) {
    const int last = max_sectors > 0 ? std::min(count, q.next_sector + max_sectors) : count;
    search_sectors(q.next_sector, last);
    q.next_sector = last;
    // In slices, the candidates' refinement is a slice of its own.
    if (max_sectors > 0) return false;
  }
  if (!finish_search()) return false;
  localized_ = true;
  bad_run_ = 0;
  lost_scans_ = 0;
  score_level_ = 0.0F;
  ++counters_.relocalisations;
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
  last_n_ = n;
  LocalizeResult out{pose_, false, 0.0F};
  if (n < kMinPoints) {
    ++counters_.empty_scans;
    out.localized = localized_;
    return out;
  }
  if (hint_pending_) {
    // The operator's pose, searched for on this scan (in the background, or below).
    hint_pending_ = false;
    start_search(n, SearchKind::kHint);
  }
  if (!localized_) {
    ++counters_.lost_scans;
    if (!search_.active || search_.kind == SearchKind::kCheck) {
      // Whole searches take a good part of a second on a building-sized map: in one call
      // every global_every scans, or in sectors over the scans that follow this one.
      const bool start = p_.sectors_per_scan > 0 || p_.search_in_background ||
                         lost_scans_ % static_cast<std::uint64_t>(p_.global_every) == 0;
      ++lost_scans_;
      if (start) {
        start_search(n, SearchKind::kLost);
      } else {
        search_.active = false;
      }
    }
    if (search_.active && !p_.search_in_background) (void)continue_search(p_.sectors_per_scan);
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
    if (search_.active) {
      if (!p_.search_in_background && continue_search(p_.sectors_per_scan)) {
        out.score = match_score(map_, points_, n, pose_);  // moved
      }
    } else {
      const bool dropped = score_level_ > 0.0F && out.score < p_.verify_drop * score_level_;
      if (dropped || (p_.verify_every > 0 && ++since_verify_ >= p_.verify_every)) {
        since_verify_ = 0;
        start_search(n, SearchKind::kCheck);  // from the next scan on, beside the tracking
        search_.dropped = dropped;
      }
    }
    score_level_ = score_level_ > 0.0F ? 0.9F * score_level_ + 0.1F * out.score : out.score;
  } else {
    ++counters_.bad_fits;
    if (++bad_run_ >= p_.lost_after) localized_ = false;  // the next scan searches the map
  }
  out.pose = pose_;
  out.localized = localized_;
  return out;
}

}  // namespace strider::perception
