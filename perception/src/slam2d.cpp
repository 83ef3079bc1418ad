#include "strider/perception/slam2d.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace strider::perception {

namespace {

constexpr std::uint32_t kNone = 0xffffffffU;
constexpr double kNsToS = 1e-9;

struct NodeRecord {
  core::Pose2 local{};
  core::TimeNs stamp = 0;
  std::uint32_t members[2] = {kNone, kNone};
};

struct ActiveSubmap {
  bool used = false;
  std::uint32_t id = kNone;
  std::uint32_t anchor = kNone;
  core::Pose2 anchor_local{};
  int insertions = 0;
};

struct FinishedSubmap {
  std::uint32_t id = kNone;
  std::uint32_t anchor = kNone;
  core::Pose2 anchor_local{};
  std::size_t offset = 0, bytes = 0;
  GridView view{};
  std::uint32_t search_counter = 0;
  bool alive = false;
};

struct CellBox {
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;  // inclusive
};

struct Pending {
  std::uint32_t node = kNone;
  std::size_t count = 0;
  Point2f* points = nullptr;
};

// Robot-frame points into the local frame at pose.
void transform_points(const core::Pose2& pose, const Point2f* in, std::size_t n, Point2f* out) {
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  for (std::size_t i = 0; i < n; ++i) {
    out[i] = {static_cast<float>(pose.x + c * in[i].x - s * in[i].y),
              static_cast<float>(pose.y + s * in[i].x + c * in[i].y)};
  }
}

}  // namespace

struct Slam2D::Impl {
  SlamParams p;
  GridTables tables;
  SubmapGrid grids[2];
  ActiveSubmap active[2];
  FinishedSubmap* finished = nullptr;
  std::uint8_t* ring = nullptr;
  std::size_t ring_head = 0;
  std::uint32_t next_submap = 0, oldest_finished = 0, finished_count = 0;
  NodeRecord* nodes = nullptr;
  PoseGraph2D graph;
  Point2f* hits = nullptr;
  Point2f* misses = nullptr;
  Point2f* match = nullptr;
  Point2f* world_hits = nullptr;
  Point2f* world_misses = nullptr;
  Pending* pending = nullptr;
  Point2f* pending_points = nullptr;
  std::size_t pending_cap = 256, pending_head = 0, pending_size = 0;
  std::size_t batch_size = 0;       // pending nodes in the batch being searched (0: none)
  std::uint32_t cursor_submap = 0;  // a sliced batch goes on at this submap id ...
  std::size_t cursor_node = 0;      // ... and this node of the batch
  PrecomputedGrid* slots = nullptr;
  std::uint64_t* slot_use = nullptr;
  std::uint64_t use_clock = 0;
  CorrelativeMatcher local_matcher, loop_matcher;
  // State of the real-time path.
  bool have_scan = false, have_node = false;
  core::Pose2 last_odom{}, last_local{}, last_node_local{};
  core::TimeNs last_stamp = 0, last_node_stamp = 0;
  double last_dt = 0.1;
  // Where the odometry last changed: its pose there and the estimate of that scan. An odometry
  // that repeats its pose while the robot moves (a stalled encoder stream, real logs have them)
  // and then catches up is measured from here, not from the stale pose: its catch-up holds the
  // motion the scans already matched. After odometry_stall_max the robot was standing.
  core::Pose2 anchor_odom{}, anchor_pose{};
  core::TimeNs anchor_stamp = 0;
  bool have_anchor = false;
  std::uint32_t last_node = kNone;
  int nodes_since_opt = 0, loops_since_opt = 0;

  // A submap's local frame (where its grid lies) in the map frame, from its anchor node.
  [[nodiscard]] core::Pose2 to_map(std::uint32_t anchor, const core::Pose2& anchor_local) const {
    return compose(graph.pose(anchor), inverse(anchor_local));
  }
  // fn(grid, the cells it has seen, its local frame in the map frame) for every live submap.
  template <class Fn>
  void for_each_submap(Fn&& fn) const {
    for (std::uint32_t k = 0; k < finished_count; ++k) {
      const FinishedSubmap& s = finished[(oldest_finished + k) % p.max_submaps];
      if (s.alive)
        fn(s.view, CellBox{0, 0, s.view.width - 1, s.view.height - 1},
           to_map(s.anchor, s.anchor_local));
    }
    for (int k = 0; k < 2; ++k) {
      CellBox box;
      if (active[k].used && grids[k].bounds(box.x0, box.y0, box.x1, box.y1)) {
        fn(grids[k].view(), box, to_map(active[k].anchor, active[k].anchor_local));
      }
    }
  }
  void finish_oldest(SlamCounters& c);
  bool store_finished(const ActiveSubmap& a, const SubmapGrid& g, SlamCounters& c);
  void evict_oldest(SlamCounters& c);
  PrecomputedGrid* precomputed(const FinishedSubmap& s, SlamCounters& c);
};

namespace {
// Bitwise the same pose: an odometry stream that repeats itself (not one that barely moved).
bool same_pose(const core::Pose2& a, const core::Pose2& b) {
  return a.x == b.x && a.y == b.y && a.yaw == b.yaw;
}
}  // namespace

const char* check_slam_params(const SlamParams& p) {
  if (!(p.resolution >= 0.01 && p.resolution <= 1.0)) return "resolution must be in [0.01, 1] m";
  if (!(p.min_range >= 0.0 && p.max_range > p.min_range))
    return "max_range must exceed min_range >= 0";
  if (p.submap_cells < 64 || p.submap_cells > 8192) return "submap_cells must be in [64, 8192]";
  if (p.scans_per_submap < 2) return "scans_per_submap must be at least 2";
  if (p.max_points < 8 || p.max_nodes < 2 || p.max_submaps < 2 || p.local_search_points < 8 ||
      p.loop_points < 8) {
    return "capacities too small";
  }
  if (!(p.odometry_stall_max >= 0.0)) return "odometry_stall_max must be >= 0";
  if (p.loop_depth < 1 || p.loop_depth > 9) return "loop_depth must be in [1, 9]";
  if (!(p.point_spacing > 0.0)) return "point_spacing must be positive";
  if (p.loop_stride < 1 || p.optimize_every < 1 || p.loop_batch < 1)
    return "loop_stride, loop_batch and optimize_every must be >= 1";
  if (!(p.local_window.linear >= 0.0 && p.local_window.angular >= 0.0))
    return "local_window must be >= 0";
  if (!(p.loop_window.linear > 0.0 && p.loop_window.angular > 0.0))
    return "loop_window must be > 0";
  if (!(p.update.hit_probability > 0.5F && p.update.hit_probability < 0.9F) ||
      !(p.update.miss_probability < 0.5F && p.update.miss_probability > 0.1F)) {
    return "hit_probability must be in (0.5, 0.9) and miss_probability in (0.1, 0.5)";
  }
  return "";
}

Slam2D::Slam2D() : impl_(std::make_unique<Impl>()) {}
Slam2D::~Slam2D() = default;

bool Slam2D::init(const SlamParams& params) {
  if (check_slam_params(params)[0] != '\0') return false;
  Impl& m = *impl_;
  m.p = params;
  const SlamParams& p = m.p;
  const double ray_cells = std::max(p.max_range, p.miss_ray_length) / p.resolution + 2.0;
  const auto max_updates = static_cast<std::size_t>(static_cast<double>(p.max_points) * ray_cells);
  bool ok = m.tables.init(arena_, p.update);
  for (SubmapGrid& g : m.grids)
    ok = ok && g.init(arena_, p.submap_cells, p.resolution, max_updates);
  m.finished = arena_.allocate<FinishedSubmap>(p.max_submaps);
  m.ring = arena_.allocate<std::uint8_t>(p.submap_bytes);
  m.nodes = arena_.allocate<NodeRecord>(p.max_nodes);
  m.hits = arena_.allocate<Point2f>(p.max_points);
  m.misses = arena_.allocate<Point2f>(p.max_points);
  m.match = arena_.allocate<Point2f>(p.max_points);
  m.world_hits = arena_.allocate<Point2f>(p.max_points);
  m.world_misses = arena_.allocate<Point2f>(p.max_points);
  m.pending = arena_.allocate<Pending>(m.pending_cap);
  m.pending_points = arena_.allocate<Point2f>(m.pending_cap * p.loop_points);
  m.slots = arena_.allocate<PrecomputedGrid>(p.precomputed_slots);
  m.slot_use = arena_.allocate<std::uint64_t>(p.precomputed_slots);
  ok = ok && m.finished != nullptr && m.ring != nullptr && m.nodes != nullptr &&
       m.hits != nullptr && m.misses != nullptr && m.match != nullptr && m.world_hits != nullptr &&
       m.world_misses != nullptr && m.pending != nullptr && m.pending_points != nullptr &&
       m.slots != nullptr && m.slot_use != nullptr;
  if (!ok) return false;
  for (std::size_t i = 0; i < p.max_submaps; ++i) new (&m.finished[i]) FinishedSubmap();
  for (std::size_t i = 0; i < p.max_nodes; ++i) new (&m.nodes[i]) NodeRecord();
  for (std::size_t i = 0; i < m.pending_cap; ++i) {
    new (&m.pending[i]) Pending();
    m.pending[i].points = m.pending_points + i * p.loop_points;
  }
  for (std::size_t i = 0; i < p.precomputed_slots; ++i) {
    new (&m.slots[i]) PrecomputedGrid();
    m.slot_use[i] = 0;
    ok = ok && m.slots[i].init(arena_, p.precomputed_cells, p.loop_depth);
  }
  MatcherLimits local_limits;
  local_limits.max_points = p.local_search_points;
  local_limits.max_angles = 2001;
  local_limits.max_candidates = 16;
  MatcherLimits loop_limits;
  loop_limits.max_points = p.loop_points;
  loop_limits.max_angles = 2001;
  loop_limits.max_candidates = 400000;
  ok = ok && m.local_matcher.init(arena_, local_limits) && m.loop_matcher.init(arena_, loop_limits);
  // Constraints: one per consecutive pair plus closures; a generous multiple of the nodes.
  ok = ok && m.graph.init(arena_, p.max_nodes, p.max_nodes * 8, p.max_factor_entries);
  arena_.seal();
  return ok;
}

std::size_t Slam2D::node_count() const {
  return impl_->graph.node_count();
}

void Slam2D::Impl::evict_oldest(SlamCounters& c) {
  FinishedSubmap& s = finished[oldest_finished % p.max_submaps];
  if (s.alive && s.id == oldest_finished) {
    s.alive = false;
    ++c.recycled_submaps;
  }
  ++oldest_finished;
  --finished_count;
}

bool Slam2D::Impl::store_finished(const ActiveSubmap& a, const SubmapGrid& g, SlamCounters& c) {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  if (!g.bounds(x0, y0, x1, y1)) return false;
  const GridView v = g.view();
  const std::size_t w = static_cast<std::size_t>(x1 - x0) + 1;
  const std::size_t h = static_cast<std::size_t>(y1 - y0) + 1;
  const std::size_t bytes = w * h;
  if (bytes > p.submap_bytes) return false;
  if (finished_count == p.max_submaps) evict_oldest(c);
  if (ring_head + bytes > p.submap_bytes) ring_head = 0;
  while (finished_count > 0) {
    const FinishedSubmap& o = finished[oldest_finished % p.max_submaps];
    const bool overlap = o.offset < ring_head + bytes && ring_head < o.offset + o.bytes;
    if (!overlap) break;
    evict_oldest(c);
  }
  std::uint8_t* dst = ring + ring_head;
  for (std::size_t y = 0; y < h; ++y) {
    std::memcpy(dst + y * w,
                v.cells + (static_cast<std::size_t>(y0) + y) * static_cast<std::size_t>(v.width) +
                    static_cast<std::size_t>(x0),
                w);
  }
  FinishedSubmap& s = finished[a.id % p.max_submaps];
  s.id = a.id;
  s.anchor = a.anchor;
  s.anchor_local = a.anchor_local;
  s.offset = ring_head;
  s.bytes = bytes;
  s.view = GridView{dst,
                    static_cast<int>(w),
                    static_cast<int>(h),
                    v.resolution,
                    v.origin_x + x0 * v.resolution,
                    v.origin_y + y0 * v.resolution};
  s.search_counter = 0;
  s.alive = true;
  if (finished_count == 0) oldest_finished = a.id;
  ++finished_count;
  ring_head += bytes;
  return true;
}

void Slam2D::Impl::finish_oldest(SlamCounters& c) {
  // active[0] is the older one; it leaves, active[1] moves up.
  if (!store_finished(active[0], grids[0], c)) ++c.recycled_submaps;
  std::swap(grids[0], grids[1]);
  active[0] = active[1];
  active[1] = ActiveSubmap{};
}

PrecomputedGrid* Slam2D::Impl::precomputed(const FinishedSubmap& s, SlamCounters& c) {
  std::size_t victim = 0;
  for (std::size_t i = 0; i < p.precomputed_slots; ++i) {
    if (slots[i].source() == s.id) {
      slot_use[i] = ++use_clock;
      return &slots[i];
    }
    if (slot_use[i] < slot_use[victim]) victim = i;
  }
  ++c.precompute_misses;
  if (!slots[victim].build(s.view)) return nullptr;
  slots[victim].set_source(s.id);
  slot_use[victim] = ++use_clock;
  return &slots[victim];
}

ScanResult Slam2D::add_scan(const LaserScan& scan) {
  Impl& m = *impl_;
  const SlamParams& p = m.p;
  ScanResult out{};
  ++counters_.scans;
  // Time: a step back is counted and treated as no time passing.
  double dt = m.last_dt;
  if (m.have_scan) {
    if (scan.stamp < m.last_stamp) {
      ++counters_.time_backwards;
      dt = 0.0;
    } else {
      dt = static_cast<double>(scan.stamp - m.last_stamp) * kNsToS;
    }
  }
  // Odometry motion since the last scan; a jump (or no odometry) falls back on no motion.
  core::Pose2 motion{};
  bool jumped = false;
  bool caught_up = false;  // odometry moved again after repeating its pose: from the anchor
  bool fresh = false;      // the odometry moved (or is the first): this scan becomes the anchor
  if (scan.has_odom && finite(scan.odom)) {
    fresh = !m.have_scan || !same_pose(scan.odom, m.last_odom);
    if (m.have_scan) {
      const double since_anchor = static_cast<double>(scan.stamp - m.anchor_stamp) * kNsToS;
      caught_up = fresh && m.have_anchor && same_pose(m.anchor_odom, m.last_odom) &&
                  m.anchor_stamp < m.last_stamp && since_anchor <= p.odometry_stall_max;
      const double span = caught_up ? since_anchor : dt;
      motion = between(caught_up ? m.anchor_odom : m.last_odom, scan.odom);
      const double allowed_t = p.max_speed * std::max(span, 0.05) + 0.05;
      const double allowed_r = p.max_turn_rate * std::max(span, 0.05) + 0.05;
      if (!finite(motion) || std::hypot(motion.x, motion.y) > allowed_t ||
          std::fabs(motion.yaw) > allowed_r) {
        ++counters_.odom_jumps;
        jumped = true;
        caught_up = false;
        motion = core::Pose2{};
      }
    }
    m.last_odom = scan.odom;
  }
  core::Pose2 prior = m.have_scan ? compose(m.last_local, motion) : core::Pose2{};
  if (caught_up) {
    prior = compose(m.anchor_pose, motion);  // motion is from the anchor here
    motion = between(m.last_local, prior);   // this interval's share, for de-skew and gating
    ++counters_.odom_catch_ups;
  }
  // Points in the robot frame; readings out of range become free space.
  std::size_t nh = 0, nm = 0;
  const std::size_t count = std::min(scan.count, p.max_points);
  const double duration = p.scan_duration;
  for (std::size_t i = 0; i < count; ++i) {
    const float r = scan.ranges[i];
    const double a = scan.angle_min + static_cast<double>(i) * scan.angle_increment;
    if (!std::isfinite(r) || r < 0.0F) {
      ++counters_.invalid_readings;
      continue;
    }
    const bool no_return = scan.no_return_range > 0.0 && r >= scan.no_return_range;
    if (!no_return && r < p.min_range) continue;
    double px, py;
    if (no_return || r > p.max_range) {
      px = scan.sensor_x + p.miss_ray_length * std::cos(a);
      py = p.miss_ray_length * std::sin(a);
      m.misses[nm++] = {static_cast<float>(px), static_cast<float>(py)};
      continue;
    }
    px = scan.sensor_x + r * std::cos(a);
    py = r * std::sin(a);
    if (duration > 0.0 && dt > 0.0 && count > 1) {
      // De-skew: the beam's offset from the scan's middle, on the last interval's motion.
      const double f =
          (static_cast<double>(i) / static_cast<double>(count - 1) - 0.5) * duration / dt;
      const core::Pose2 d{motion.x * f, motion.y * f, motion.yaw * f};
      const core::Pose2 q = compose(d, core::Pose2{px, py, 0.0});
      px = q.x;
      py = q.y;
    }
    m.hits[nh++] = {static_cast<float>(px), static_cast<float>(py)};
  }
  if (scan.count > p.max_points) counters_.invalid_readings += scan.count - p.max_points;
  m.have_scan = true;
  m.last_stamp = std::max(m.last_stamp, scan.stamp);
  if (dt > 0.0) m.last_dt = dt;
  out.local = prior;
  if (nh < p.min_scan_points) {
    ++counters_.empty_scans;
    m.last_local = prior;
    out.global = compose(correction_.load(), prior);
    out.reference_node = m.have_node ? static_cast<long>(m.last_node) : -1;
    if (m.have_node) out.from_reference = between(m.last_node_local, prior);
    return out;
  }
  // Match points: evenly spaced along the scan, the spacing halved until enough remain.
  std::size_t nmatch = 0;
  for (double spacing = p.point_spacing;; spacing *= 0.5) {
    nmatch = 0;
    const double s2 = spacing * spacing;
    Point2f last{std::numeric_limits<float>::max(), 0.0F};
    for (std::size_t i = 0; i < nh; ++i) {
      const double dx = m.hits[i].x - last.x, dy = m.hits[i].y - last.y;
      if (dx * dx + dy * dy >= s2) {
        m.match[nmatch++] = m.hits[i];
        last = m.hits[i];
      }
    }
    if (nmatch >= p.min_match_points || nmatch == nh || spacing < 1e-3) break;
  }
  const bool still = m.have_node && std::hypot(motion.x, motion.y) < p.still_distance &&
                     std::fabs(motion.yaw) < p.still_angle;
  core::Pose2 pose = prior;
  if (m.active[0].used && m.active[0].insertions > 0) {
    const GridView g = m.grids[0].view();
    auto match_with = [&](const SearchWindow& window, bool search) {
      TrackOptions o;
      o.window = window;
      o.search = search;
      o.translation_penalty = p.local_translation_penalty;
      o.rotation_penalty = p.local_rotation_penalty;
      o.weights = p.local_weights;
      o.disagreement = p.odometry_disagreement;
      const TrackResult t = track_scan(m.local_matcher, g, m.match, nmatch, prior, o);
      out.score = t.score;
      if (t.disagreed) ++counters_.odometry_disagreements;
      return t.pose;
    };
    core::Pose2 matched = match_with(p.local_window, p.correlative_search);
    bool good = finite(matched) && out.score >= p.min_local_score;
    if (!good || jumped) {
      // Lost (or odometry unusable): the wide window, once.
      ++counters_.recovery_searches;
      const core::Pose2 wide = match_with(p.recovery_window, true);
      if (finite(wide) && out.score >= p.min_local_score) {
        matched = wide;
        good = true;
      }
    }
    if (good) {
      const core::Pose2 d = between(prior, matched);
      if (still && std::hypot(d.x, d.y) < p.still_hold_distance &&
          std::fabs(d.yaw) < p.still_hold_angle) {
        ++counters_.gated_still;  // standing: matcher noise does not move the pose
      } else {
        pose = matched;
      }
      out.matched = true;
      ++counters_.matched;
    } else {
      ++counters_.rejected_matches;
    }
  }
  m.last_local = pose;
  out.local = pose;
  if (fresh) {
    m.anchor_odom = scan.odom;
    m.anchor_pose = pose;
    m.anchor_stamp = scan.stamp;
    m.have_anchor = true;
  }
  // Motion filter: a node (an insertion) only when the robot has moved or time has passed.
  bool make_node = !m.have_node;
  if (m.have_node) {
    const core::Pose2 d = between(m.last_node_local, pose);
    make_node = std::hypot(d.x, d.y) > p.node_distance || std::fabs(d.yaw) > p.node_angle ||
                static_cast<double>(scan.stamp - m.last_node_stamp) * kNsToS > p.node_time;
  }
  if (make_node && m.graph.node_count() == p.max_nodes) {
    ++counters_.graph_full;
    make_node = false;
  }
  if (make_node) {
    const core::Pose2 global =
        m.have_node ? compose(m.graph.pose(m.last_node), between(m.last_node_local, pose)) : pose;
    const long id = m.graph.add_node(global);
    const auto nid = static_cast<std::uint32_t>(id);
    NodeRecord& rec = m.nodes[nid];
    rec = NodeRecord{};
    rec.local = pose;
    rec.stamp = scan.stamp;
    if (m.have_node) {
      GraphConstraint c;
      c.from = m.last_node;
      c.to = nid;
      c.relative = between(m.last_node_local, pose);
      c.sigma_translation = p.local_sigma_translation;
      c.sigma_rotation = p.local_sigma_rotation;
      (void)m.graph.add_constraint(c);
    }
    // Submaps: start one when none is active or the newer one is half full.
    if (!m.active[0].used) {
      m.active[0] = ActiveSubmap{true, m.next_submap++, nid, pose, 0};
      m.grids[0].reset(pose.x, pose.y);
      ++counters_.submaps;
    } else if (!m.active[1].used && m.active[0].insertions >= p.scans_per_submap / 2) {
      m.active[1] = ActiveSubmap{true, m.next_submap++, nid, pose, 0};
      m.grids[1].reset(pose.x, pose.y);
      ++counters_.submaps;
    }
    const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
    transform_points(pose, m.hits, nh, m.world_hits);
    transform_points(pose, m.misses, nm, m.world_misses);
    const double sx = pose.x + c * scan.sensor_x, sy = pose.y + s * scan.sensor_x;
    for (int k = 0; k < 2; ++k) {
      if (!m.active[k].used) continue;
      m.grids[k].insert(sx, sy, m.world_hits, nh, m.world_misses, nm, m.tables);
      ++m.active[k].insertions;
      rec.members[k] = m.active[k].id;
    }
    if (m.active[0].insertions >= p.scans_per_submap) m.finish_oldest(counters_);
    // Queue the node for the loop-closure search with its points (subsampled evenly).
    if (p.loop_closure) {
      if (m.pending_size == m.pending_cap) {
        m.pending_head = (m.pending_head + 1) % m.pending_cap;
        --m.pending_size;
      }
      Pending& q = m.pending[(m.pending_head + m.pending_size) % m.pending_cap];
      q.node = nid;
      const std::size_t stride = (nmatch + p.loop_points - 1) / p.loop_points;
      q.count = 0;
      for (std::size_t i = 0; i < nmatch && q.count < p.loop_points;
           i += std::max<std::size_t>(stride, 1)) {
        q.points[q.count++] = m.match[i];
      }
      ++m.pending_size;
    }
    m.have_node = true;
    m.last_node = nid;
    m.last_node_local = pose;
    m.last_node_stamp = scan.stamp;
    ++m.nodes_since_opt;
    ++counters_.nodes;
    out.node = id;
  }
  out.reference_node = static_cast<long>(m.last_node);
  out.from_reference = between(m.last_node_local, pose);
  const core::Pose2 corr = correction_.load();
  out.global = compose(corr, pose);
  return out;
}

bool Slam2D::run_background(bool force_optimize, std::size_t max_searches) {
  Impl& m = *impl_;
  const SlamParams& p = m.p;
  // A batch of nodes at a time, submap by submap: each submap's pyramid is built once per batch.
  // With max_searches the batch is searched in slices: the cursor (submap id, node) says where
  // the next call goes on.
  if (m.batch_size == 0 && m.pending_size > 0 &&
      (force_optimize || m.pending_size >= static_cast<std::size_t>(p.loop_batch))) {
    m.batch_size = m.pending_size;
    m.cursor_submap = 0;
    m.cursor_node = 0;
  }
  if (m.batch_size > 0) {
    std::size_t searches = 0;
    bool paused = false;
    for (std::uint32_t k = 0; k < m.finished_count && !paused; ++k) {
      FinishedSubmap& s = m.finished[(m.oldest_finished + k) % p.max_submaps];
      if (!s.alive || s.id < m.cursor_submap) continue;
      const core::Pose2 g_anchor = m.graph.pose(s.anchor);
      PrecomputedGrid* pre = nullptr;
      for (std::size_t j = s.id == m.cursor_submap ? m.cursor_node : 0; j < m.batch_size; ++j) {
        const Pending& q = m.pending[(m.pending_head + j) % m.pending_cap];
        const NodeRecord& rec = m.nodes[q.node];
        if (s.id == rec.members[0] || s.id == rec.members[1]) continue;
        const core::Pose2 g_node = m.graph.pose(q.node);
        if (std::hypot(g_anchor.x - g_node.x, g_anchor.y - g_node.y) > p.loop_distance) continue;
        if ((s.search_counter % static_cast<std::uint32_t>(p.loop_stride)) != 0) {
          ++s.search_counter;
          continue;
        }
        if (max_searches > 0 && searches >= max_searches) {
          m.cursor_submap = s.id;
          m.cursor_node = j;
          paused = true;
          break;
        }
        ++s.search_counter;
        ++searches;
        if (pre == nullptr) pre = m.precomputed(s, counters_);
        if (pre == nullptr) break;
        ++counters_.loop_searches;
        const core::Pose2 guess = compose(s.anchor_local, between(g_anchor, g_node));
        const SearchResult sr = m.loop_matcher.search_bnb(*pre, q.points, q.count, guess,
                                                          p.loop_window, p.loop_min_score);
        if (!sr.found) continue;
        const RefineResult rr =
            refine_pose(s.view, q.points, q.count, sr.pose, sr.pose, p.loop_weights);
        if (!finite(rr.pose) ||
            match_score(s.view, q.points, q.count, rr.pose) < p.loop_min_score) {
          continue;
        }
        GraphConstraint c;
        c.from = s.anchor;
        c.to = q.node;
        c.relative = between(s.anchor_local, rr.pose);
        c.sigma_translation = p.loop_sigma_translation;
        c.sigma_rotation = p.loop_sigma_rotation;
        c.robust = true;
        if (m.graph.add_constraint(c)) {
          ++counters_.loop_closures;
          ++m.loops_since_opt;
        }
      }
    }
    if (paused) return false;
    m.pending_head = (m.pending_head + m.batch_size) % m.pending_cap;
    m.pending_size -= m.batch_size;
    m.batch_size = 0;
  }
  const bool due = m.loops_since_opt > 0 && m.nodes_since_opt >= p.optimize_every;
  if (!(due || (force_optimize && m.loops_since_opt > 0))) return false;
  const GraphStats st = m.graph.optimize(p.optimize_iterations, p.huber_scale);
  counters_.factor_peak = m.graph.factor_peak();
  if (st.factor_full) ++counters_.factor_full;
  ++counters_.optimisations;
  m.nodes_since_opt = 0;
  m.loops_since_opt = 0;
  if (m.have_node) {
    correction_.store(m.to_map(m.last_node, m.nodes[m.last_node].local));
  }
  return true;
}

Slam2D::MapImage Slam2D::map_extent(double resolution) const {
  MapImage info;
  info.resolution = resolution;
  double x0 = std::numeric_limits<double>::max(), y0 = x0, x1 = -x0, y1 = -x0;
  impl_->for_each_submap([&](const GridView& v, const CellBox& box, const core::Pose2& to_map) {
    const double xs[2] = {v.origin_x + box.x0 * v.resolution,
                          v.origin_x + (box.x1 + 1) * v.resolution};
    const double ys[2] = {v.origin_y + box.y0 * v.resolution,
                          v.origin_y + (box.y1 + 1) * v.resolution};
    for (double x : xs) {
      for (double y : ys) {
        const core::Pose2 q = compose(to_map, core::Pose2{x, y, 0.0});
        x0 = std::min(x0, q.x);
        y0 = std::min(y0, q.y);
        x1 = std::max(x1, q.x);
        y1 = std::max(y1, q.y);
      }
    }
  });
  if (x1 < x0) return info;
  info.origin_x = std::floor(x0 / resolution) * resolution;
  info.origin_y = std::floor(y0 / resolution) * resolution;
  info.width = static_cast<int>(std::ceil((x1 - info.origin_x) / resolution)) + 1;
  info.height = static_cast<int>(std::ceil((y1 - info.origin_y) / resolution)) + 1;
  return info;
}

void Slam2D::render(MapImage& info, std::int8_t* out, std::size_t capacity) const {
  const std::size_t n =
      static_cast<std::size_t>(info.width) * static_cast<std::size_t>(info.height);
  if (n == 0 || n > capacity) return;
  std::fill(out, out + n, static_cast<std::int8_t>(-1));
  const float* prob = match_table().prob;
  impl_->for_each_submap([&](const GridView& v, const CellBox& box, const core::Pose2& to_map) {
    const double c = std::cos(to_map.yaw), s = std::sin(to_map.yaw);
    for (int y = box.y0; y <= box.y1; ++y) {
      for (int x = box.x0; x <= box.x1; ++x) {
        const std::uint8_t code = v.at(x, y);
        if (code == 0) continue;
        const double lx = v.origin_x + (x + 0.5) * v.resolution;
        const double ly = v.origin_y + (y + 0.5) * v.resolution;
        const double gx = to_map.x + c * lx - s * ly, gy = to_map.y + s * lx + c * ly;
        const int ix = static_cast<int>(std::floor((gx - info.origin_x) / info.resolution));
        const int iy = static_cast<int>(std::floor((gy - info.origin_y) / info.resolution));
        if (ix < 0 || iy < 0 || ix >= info.width || iy >= info.height) continue;
        std::int8_t& cell =
            out[static_cast<std::size_t>(iy) * static_cast<std::size_t>(info.width) +
                static_cast<std::size_t>(ix)];
        const auto value = static_cast<std::int8_t>(std::lround(prob[code] * 100.0F));
        cell = std::max(cell, value);  // a wall any submap saw stays a wall
      }
    }
  });
}

core::Pose2 Slam2D::pose_of(const ScanResult& r) const {
  return r.reference_node >= 0
             ? compose(impl_->graph.pose(static_cast<std::size_t>(r.reference_node)),
                       r.from_reference)
             : r.local;
}

core::Status SlamPoseSource::read(hal::PoseEstimate& out) {
  out = value_.load();
  return out.stamp == 0 ? core::Status::no_data() : core::Status::ok();
}

}  // namespace strider::perception
