#include "localization.hpp"

#include <algorithm>
#include <cmath>

#include "strider/perception/slam_types.hpp"

namespace strider::app {

using perception::between;
using perception::compose;

void MapPose::bind(hal::PoseSource* odometry, const core::Pose2& start, double max_speed,
                   double max_turn_rate) {
  odometry_ = odometry;
  start_ = start;
  max_speed_ = max_speed;
  max_turn_rate_ = max_turn_rate;
}

void MapPose::publish(const core::Pose2& map_pose, const core::Pose2& odom, core::TimeNs stamp) {
  anchor_.store({map_pose, odom, stamp, true});
}

core::Status MapPose::read(hal::PoseEstimate& out) {
  hal::PoseEstimate odom;
  if (odometry_ == nullptr || !odometry_->read(odom).is_ok()) return core::Status::no_data();
  const Anchor a = anchor_.load();
  if (!a.valid) {
    // Before the first scan: the odometry from the start (its frame begins there).
    out = {compose(start_, odom.pose), odom.stamp};
    return core::Status::ok();
  }
  const core::Pose2 d = between(a.odom, odom.pose);
  const double dt = std::max(0.0, core::to_seconds(odom.stamp - a.stamp));
  if (std::hypot(d.x, d.y) > max_speed_ * dt + 0.05 ||
      std::fabs(d.yaw) > max_turn_rate_ * dt + 0.05) {
    glitches_.fetch_add(1, std::memory_order_relaxed);
    out = {a.map, odom.stamp};  // an odometry glitch since the scan: not followed
    return core::Status::ok();
  }
  out = {compose(a.map, d), odom.stamp};
  return core::Status::ok();
}

bool LocalizationTask::init(const perception::SlamParams& params, std::uint32_t queue,
                            std::size_t sample_capacity, const hal::LaserScannerInfo& info,
                            const core::Pose3& mount, const char* scanner,
                            const perception::GridView* prior_map, core::ErrorText& error) {
  // Slam2D takes a scanner on the robot's x axis with a level scan plane; its yaw is folded
  // into the beam angles.
  const bool level = std::fabs(mount.r[8] - 1.0) < 1e-3;
  if (!level || std::fabs(mount.t.y) > 0.01) {
    error.set(
        "init: sensors.%s.mount: localization needs the scanner level (roll, pitch 0) and "
        "on the robot's x axis (y within 0.01 m)",
        scanner);
    return false;
  }
  if (info.steps == 0 || info.steps > LocalizationScan::kMaxBeams) {
    error.set("init: sensors.%s.steps: localization takes 1 to %zu beams per scan", scanner,
              LocalizationScan::kMaxBeams);
    return false;
  }
  perception::SlamParams p = params;
  p.max_points = std::max<std::size_t>(p.max_points, info.steps);
  p.max_range = std::min<double>(p.max_range, info.range_max);
  p.min_range = std::max<double>(p.min_range, info.range_min);
  p.scan_duration = core::to_seconds(info.time_increment * static_cast<core::TimeNs>(info.steps));
  // Loop-closure pyramids: a finished submap is at most one active submap's size.
  p.precomputed_cells = static_cast<std::size_t>(p.submap_cells) * p.submap_cells;
  p.precomputed_slots = 4;
  params_ = p;
  if (prior_map != nullptr) {
    if (!localize_on(*prior_map, error)) return false;
  } else if (!slam.init(p)) {
    error.set("init: localization: the SLAM buffers do not fit");
    return false;
  }
  angle_min = info.angle_min + std::atan2(mount.r[3], mount.r[0]);
  angle_increment = info.angle_increment;
  sensor_x = mount.t.x;
  range_max = info.range_max;
  half_scan = info.time_increment * static_cast<core::TimeNs>(info.steps) / 2;
  if (!ring.init(arena, queue) || !odom_history.init(arena, 64) ||
      !samples.init(arena, sample_capacity)) {
    error.set("init: localization buffers");
    return false;
  }
  return true;
}

bool LocalizationTask::localize_on(const perception::GridView& codes, core::ErrorText& error) {
  // The SLAM's real-time matcher settings and this robot's odometry-jump gate, so the two
  // sources track alike.
  const perception::SlamParams& sp = params_;
  perception::LocalizerParams lp;
  lp.max_points = sp.max_points;
  lp.min_range = sp.min_range;
  lp.max_range = sp.max_range;
  lp.track_points = sp.local_search_points;
  lp.track_window = sp.local_window;
  lp.track_weights = sp.local_weights;
  lp.min_track_score = sp.min_local_score;
  lp.max_speed = sp.max_speed;
  lp.max_turn_rate = sp.max_turn_rate;
  // The whole-map search (lost, or checking the tracked pose) runs in slices of headings in
  // the background task (run_background), not in one long call on the scan path; a lost
  // robot stands meanwhile (the health monitor's localization watch).
  lp.search_in_background = true;
  // Finer sectors on larger maps, so a slice stays within the slot's budget up to about 2.3 M
  // cells (docs/localization.md).
  const perception::SearchSlicing slicing = perception::search_slicing(codes);
  lp.global_sectors = slicing.sectors;
  sectors_per_slice = slicing.per_slice;
  if (!prior.init(lp, codes)) {
    error.set("init: localization: the prior map's localizer does not fit");
    return false;
  }
  on_prior = true;
  return true;
}

void LocalizationTask::offer(const hal::LaserScan& s) {
  offered.fetch_add(1, std::memory_order_relaxed);
  LocalizationScan& staged = staged_;
  staged.stamp = s.stamp + half_scan;
  staged.count = std::min<std::uint32_t>(s.count, LocalizationScan::kMaxBeams);
  std::copy(s.ranges.begin(), s.ranges.begin() + staged.count, staged.ranges);
  if (!ring.try_push(staged)) queue_full.fetch_add(1, std::memory_order_relaxed);
}

void LocalizationTask::run(core::TimeNs now) {
  hal::PoseEstimate o;
  if (odometry->read(o).is_ok()) {
    odom_history.push(o.stamp, o.pose);
    odom_stamp_ = o.stamp;
  }
  // Only the newest queued scan: behind schedule (a long recovery search, a loaded CPU), the
  // pose from older scans is stale anyway, and matching them all would fall further behind.
  bool have = false;
  while (ring.try_pop(scan)) {
    if (have) ++counters.behind_skipped;
    have = true;
  }
  if (on_prior) {
    // The operator's pose: searched for on the next scan the localizer takes.
    PoseRequest rq;
    if (pose_requests.take(rq)) prior.set_hint({rq.x, rq.y, rq.yaw});
  }
  if (have) {
    if (odom_history.size() == 0) {
      ++counters.no_odometry;  // before the drives report: nothing to seed the match with
      return;
    }
    const core::Pose2 odom_now = odom_history.at(scan.stamp);
    const core::Pose2 moved = between(last_odom_, odom_now);
    const perception::SlamParams& sp = params_;
    // Standing only by fresh odometry: frozen encoders (a bus-off) also report no motion, and
    // then the scans are what moves the pose.
    const bool standing = scan.stamp - odom_stamp_ < kOdometryFresh &&
                          std::hypot(moved.x, moved.y) < sp.still_distance &&
                          std::fabs(moved.yaw) < sp.still_angle;
    const core::TimeNs since = scan.stamp - last_matched_;
    // A lost robot's every scan goes to the localizer: each carries a slice of its search.
    const bool lost = on_prior && !prior.localized();
    if (!lost && last_matched_ >= 0 &&
        (since < min_interval || (standing && since < kStillRecheck))) {
      // Not matched: the last estimate moved by the odometry since (what MapPose gives).
      ++(since < min_interval ? counters.rate_skipped : counters.still_skipped);
      const core::Pose2 held = compose(last_estimate_, moved);
      pose.publish(last_estimate_, last_odom_, scan.stamp);
      if (fitted_) localized_stamp = scan.stamp;  // as localized as at the last match
      if (!samples.push_back({scan.stamp, held, compose(pose_start, odom_now)})) {
        ++samples_dropped;
      }
      return;
    }
    const core::TimeNs t0 = cpu_clock->now();
    perception::LaserScan ls;
    ls.stamp = scan.stamp;
    ls.ranges = scan.ranges;
    ls.count = scan.count;
    ls.angle_min = angle_min;
    ls.angle_increment = angle_increment;
    ls.sensor_x = sensor_x;
    ls.odom = odom_now;
    ls.has_odom = true;
    const std::uint64_t jumps = on_prior ? prior.counters().odom_jumps : slam.counters().odom_jumps;
    core::Pose2 map_pose{};
    if (on_prior) {
      if (!have_origin) {
        // The prior map is in the world frame: tracking starts at the mission's start.
        prior.set_pose(compose(pose_start, ls.odom));
        have_origin = true;
      }
      const std::uint64_t fits = prior.counters().tracked + prior.counters().relocalisations;
      map_pose = prior.add_scan(ls).pose;  // while lost: the odometry carries it
      pose_in_doubt.store(prior.in_doubt(), std::memory_order_relaxed);
      fitted_ = prior.counters().tracked + prior.counters().relocalisations != fits;
      if (fitted_) localized_stamp = scan.stamp;
    } else {
      const perception::ScanResult r = slam.add_scan(ls);
      if (!have_origin) {
        // The SLAM frame starts at the first scan: there, the robot is where odometry says.
        origin = compose(pose_start, ls.odom);
        have_origin = true;
      }
      map_pose = compose(origin, r.global);
    }
    const std::uint64_t jumps_after =
        on_prior ? prior.counters().odom_jumps : slam.counters().odom_jumps;
    if (jumps_after != jumps && events != nullptr) {
      // An odometry step faster than the robot can move: ignored, the scan match decides.
      const core::Pose2 d = between(last_odom_, ls.odom);
      events->record(now, EventKind::kPoseJump, "odometry", std::hypot(d.x, d.y));
    }
    last_odom_ = ls.odom;
    pose.publish(map_pose, ls.odom, scan.stamp);
    last_estimate_ = map_pose;
    last_matched_ = scan.stamp;
    if (!samples.push_back({scan.stamp, map_pose, compose(pose_start, ls.odom)})) {
      ++samples_dropped;
    }
    const double ms = core::to_seconds(cpu_clock->now() - t0) * 1e3;
    ++counters.processed;
    counters.busy_ms += ms;
    counters.max_scan_ms = std::max(counters.max_scan_ms, ms);
  }
}

void LocalizationTask::run_background(core::TimeNs now) {
  if (on_prior) {
    // Nothing to close on a fixed map: this slot carries the global search's slices.
    if (!prior.searching()) return;
    const core::TimeNs t0 = cpu_clock->now();
    const core::Pose2 before = prior.pose();
    if (prior.search_step(sectors_per_slice) && events != nullptr) {
      // Found again: after being lost, or a check's search found it elsewhere (kidnapped).
      const core::Pose2 d = between(before, prior.pose());
      const perception::SearchKind kind = prior.search_kind();
      events->record(now, EventKind::kRelocalised,
                     kind == perception::SearchKind::kHint    ? "operator"
                     : kind == perception::SearchKind::kCheck ? "check"
                                                              : "lost",
                     std::hypot(d.x, d.y));
    }
    pose_in_doubt.store(prior.in_doubt(), std::memory_order_relaxed);
    const double ms = core::to_seconds(cpu_clock->now() - t0) * 1e3;
    ++counters.background_slices;
    counters.background_ms += ms;
    counters.max_background_ms = std::max(counters.max_background_ms, ms);
    return;
  }
  const core::TimeNs t0 = cpu_clock->now();
  (void)slam.run_background(false, searches_per_cycle);
  const double ms = core::to_seconds(cpu_clock->now() - t0) * 1e3;
  ++counters.background_slices;
  counters.background_ms += ms;
  counters.max_background_ms = std::max(counters.max_background_ms, ms);
}

}  // namespace strider::app
