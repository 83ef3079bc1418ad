#pragma once
// The robot's pose estimate (docs/localization.md). scan_ingest hands every horizontal-lidar
// scan to the localization group through a lock-free ring; there perception::Slam2D matches it
// against its submaps, seeded by the fused wheel + gyro odometry, and the loop-closure search
// and pose-graph optimisation run in bounded slices on the same thread (Slam2D is one-threaded
// by design: the slices keep every cycle short instead of a second thread sharing the graph).
// Between scans the pose is the last scan's estimate moved by the odometry since, so readers
// at any rate get a fresh pose. Everything is sized at init.
#include <atomic>
#include <cstdint>

#include "control.hpp"
#include "event_log.hpp"
#include "strider/core/arena.hpp"
#include "strider/core/error_text.hpp"
#include "strider/core/fixed_vector.hpp"
#include "strider/core/geometry.hpp"
#include "strider/core/seqlock.hpp"
#include "strider/core/spsc_ring.hpp"
#include "strider/hal/clock.hpp"
#include "strider/hal/laser_scanner.hpp"
#include "strider/hal/pose_source.hpp"
#include "strider/perception/map_localizer.hpp"
#include "strider/perception/pose_history.hpp"
#include "strider/perception/slam2d.hpp"

namespace strider::app {

// The map-frame pose for every reader: the newest scan's estimate composed with the odometry's
// motion since that scan. An odometry step faster than the robot can move (a glitch) is not
// followed; the next scan's match decides.
class MapPose final : public hal::PoseSource {
 public:
  void bind(hal::PoseSource* odometry, const core::Pose2& start, double max_speed,
            double max_turn_rate);
  // The localizer's estimate at a scan, with the odometry pose it was made from.
  void publish(const core::Pose2& map_pose, const core::Pose2& odom, core::TimeNs stamp);
  [[nodiscard]] core::Status read(hal::PoseEstimate& out) override;
  [[nodiscard]] std::uint64_t glitches() const { return glitches_.load(std::memory_order_relaxed); }

 private:
  struct Anchor {
    core::Pose2 map{}, odom{};
    core::TimeNs stamp = 0;
    bool valid = false;
  };
  hal::PoseSource* odometry_ = nullptr;
  core::Pose2 start_{};
  double max_speed_ = 2.0, max_turn_rate_ = 4.0;
  core::SeqLock<Anchor> anchor_{};
  std::atomic<std::uint64_t> glitches_{0};
};

// One scan as the localizer needs it, copied out of scan_ingest's buffers.
struct LocalizationScan {
  static constexpr std::size_t kMaxBeams = 2048;
  core::TimeNs stamp = 0;  // the scan's middle
  std::uint32_t count = 0;
  float ranges[kMaxBeams];
};

struct LocalizationSample {
  core::TimeNs stamp = 0;
  core::Pose2 estimate{};  // map frame
  core::Pose2 odometry{};  // the fused odometry alone, in the map frame (for comparison)
};

struct LocalizationTask {
  // A standing robot's scans are matched this often only (the pose holds between; a push or
  // a slipping wheel still shows in the next check): a robot waiting for an operator costs
  // next to nothing.
  static constexpr core::TimeNs kStillRecheck = 500'000'000;
  static constexpr core::TimeNs kOdometryFresh = 60'000'000;  // three control cycles
  struct Counters {
    std::uint64_t processed = 0, background_slices = 0, no_odometry = 0;
    std::uint64_t still_skipped = 0;          // scans not matched: the odometry had not moved
    std::uint64_t behind_skipped = 0;         // older queued scans passed over for the newest
    std::uint64_t rate_skipped = 0;           // scans within min_interval of the last match
    double busy_ms = 0.0, max_scan_ms = 0.0;  // add_scan time (the real-time part)
    double background_ms = 0.0, max_background_ms = 0.0;
  };
  perception::Slam2D slam;
  // With a prior map (`strider run --map`): scan-to-map localization on it instead of SLAM,
  // from the mission's start, the global search when the scans stop fitting.
  perception::MapLocalizer prior;
  bool on_prior = false;
  MapPose pose;
  hal::PoseSource* odometry = nullptr;
  const hal::Clock* cpu_clock = nullptr;  // measures ms per scan
  core::SpscRing<LocalizationScan> ring;
  LocalizationScan scan{};     // the consumer's copy (this struct lives in fixed storage)
  LocalizationScan staged_{};  // the producer's (scan_ingest's thread only)
  perception::PoseHistory odom_history;
  core::FixedVector<LocalizationSample> samples;  // one per scan, for the report
  std::uint64_t samples_dropped = 0;
  double angle_min = 0.0, angle_increment = 0.0, sensor_x = 0.0, range_max = 0.0;
  core::TimeNs half_scan = 0;
  core::Pose2 pose_start{};  // the mission's start: where the odometry frame begins
  core::Pose2 origin{};      // the SLAM frame's origin in the map frame (set at the first scan)
  bool have_origin = false;
  std::uint32_t searches_per_cycle = 4;
  core::TimeNs min_interval = 0;  // between matched scans (perception.localization.max_rate_hz)
  EventLog* events = nullptr;     // odometry jumps the localizer refused
  core::Pose2 last_odom_{};
  core::Pose2 last_estimate_{};     // the newest scan's map-frame estimate
  core::TimeNs last_matched_ = -1;  // the newest matched scan's stamp
  core::TimeNs odom_stamp_ = -1;    // the newest odometry reading's (its measurement time)
  // On a prior map: the newest scan at which the robot knew where it was (a scan that fitted,
  // or one not matched while it stood or between rate-limited matches). The health monitor
  // watches it: lost (a kidnapping, a map that no longer fits), the robot stops until the
  // global search has found it again.
  core::TimeNs localized_stamp = -1;
  static constexpr core::TimeNs kLostAfter = 500'000'000;  // the health watch's age
  int sectors_per_slice = 2;  // of the global search's sectors, per background slice (10 Hz)
  PoseMailbox pose_requests;  // the operator's pose on the prior map (strider ctl pose)
  // A check of the tracked pose is under way because the fit dropped (the planner slows
  // meanwhile: the pose may be a look-alike place's). Written here, read by the planner.
  std::atomic<bool> pose_in_doubt{false};
  bool fitted_ = false;  // the newest matched scan fitted the prior map
  Counters counters;     // localization thread only
  // scan_ingest's side: scans it could not queue (the localizer fell behind).
  std::atomic<std::uint64_t> queue_full{0};
  std::atomic<std::uint64_t> offered{0};

  // Checks the scanner's mount (level, on the robot's x axis) and sizes every buffer: the
  // SLAM's, or with `prior_map` (8-bit probability codes, copied) the localizer's on it
  // instead (no submaps are built then).
  [[nodiscard]] bool init(const perception::SlamParams& params, std::uint32_t queue,
                          std::size_t sample_capacity, const hal::LaserScannerInfo& info,
                          const core::Pose3& mount, const char* scanner,
                          const perception::GridView* prior_map, core::ErrorText& error);
  [[nodiscard]] std::size_t localizer_bytes() const {
    return on_prior ? prior.arena_bytes() : slam.arena_bytes();
  }
  // scan_ingest's thread: the scan, queued (dropped and counted when the ring is full).
  void offer(const hal::LaserScan& s);
  // The localization group: every queued scan through the real-time path.
  void run(core::TimeNs now);
  // The same group, after run(): a bounded slice of loop-closure search and optimisation.
  void run_background(core::TimeNs now);

  [[nodiscard]] const perception::SlamParams& slam_params() const { return params_; }
  core::Arena arena{"localization"};

 private:
  [[nodiscard]] bool localize_on(const perception::GridView& codes, core::ErrorText& error);
  perception::SlamParams params_{};
};

}  // namespace strider::app
