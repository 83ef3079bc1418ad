#pragma once
// 2D SLAM of the horizontal lidar (docs/localization.md). The real-time part, add_scan(),
// matches each scan against the active submap (correlative window + Levenberg-Marquardt on the
// bicubic grid), seeded by odometry, and inserts the scan when the robot has moved. The
// background part, run_background(), searches finished submaps for loop closures (branch and
// bound) and optimises the sparse pose graph; it publishes the map <- local correction
// atomically. Every buffer is sized from SlamParams at init(); finished submaps live in a ring
// of fixed bytes, the oldest recycled first.
#include <cstddef>
#include <cstdint>
#include <memory>

#include "strider/core/arena.hpp"
#include "strider/core/seqlock.hpp"
#include "strider/core/time.hpp"
#include "strider/hal/pose_source.hpp"
#include "strider/perception/pose_graph.hpp"
#include "strider/perception/scan_matcher.hpp"
#include "strider/perception/slam_grid.hpp"

namespace strider::perception {

struct SlamParams {
  // Scan preparation.
  double min_range = 0.1;        // m; closer readings are the robot itself
  double max_range = 30.0;       // m; farther readings are free space up to miss_ray_length
  double miss_ray_length = 5.0;  // m of free space for a beam without a return
  double point_spacing = 0.025;  // m between the points kept for matching
  std::size_t min_match_points =
      150;  // spacing is halved until this many remain (if the scan has them)
  std::size_t min_scan_points = 20;  // fewer valid points: the scan is skipped, counted
  double scan_duration = 0.0;        // s the scan takes (de-skew); 0 = instantaneous
  // Submaps.
  double resolution = 0.05;
  int submap_cells = 1600;    // cells per side of an active submap
  int scans_per_submap = 90;  // insertions before a submap is finished; a new one every half
  GridUpdateParams update{};
  // Real-time matching.
  bool correlative_search = true;
  SearchWindow local_window{0.1, 0.35, 10.0};
  std::size_t local_search_points = 120;    // the window search subsamples to these (LM takes all)
  double local_translation_penalty = 10.0;  // 1/m^2 on the correlative score
  double local_rotation_penalty = 1.0;      // 1/rad^2
  RefineWeights local_weights{};
  float min_local_score = 0.35F;        // below: the wide window is tried, then odometry carries on
  float odometry_disagreement = 0.05F;  // score the window's best beats the odometry-pulled fit by
  SearchWindow recovery_window{0.5, 1.2, 0.0};  // after an odometry jump or a failed match
  // Motion filter for insertions. Motion gating: when odometry reports no motion, a match
  // that moves the pose by less than the hold thresholds is matcher noise and is ignored.
  double node_distance = 0.2, node_angle = 0.0175, node_time = 5.0;
  double still_distance = 0.001, still_angle = 0.0002;
  double still_hold_distance = 0.02, still_hold_angle = 0.0087;
  // Odometry sanity: faster than this between two scans is a jump, counted and ignored.
  double max_speed = 5.0, max_turn_rate = 6.0;
  // An odometry that repeats its pose for up to this long and then moves again was stalled: its
  // catch-up is measured from the scan where it last moved (s; longer: the robot stood).
  double odometry_stall_max = 2.0;
  // Loop closure.
  bool loop_closure = true;
  double loop_distance = 15.0;  // m from a node to a finished submap's anchor to try it
  SearchWindow loop_window{4.0, 0.5236, 15.0};
  float loop_min_score = 0.55F;
  int loop_batch = 50;   // nodes searched together (one pyramid per submap and batch)
  int loop_stride = 10;  // every k-th candidate node of a submap is searched
  int loop_depth = 7;
  std::size_t loop_points = 300;
  RefineWeights loop_weights{1.0, 1.0, 1.0};
  double local_sigma_translation = 0.005, local_sigma_rotation = 0.001;
  double loop_sigma_translation = 0.03, loop_sigma_rotation = 0.005;
  double huber_scale = 3.0;
  int optimize_every = 30;  // nodes between optimisations (when there are new closures)
  int optimize_iterations = 10;
  // Capacity.
  std::size_t max_points = 1200;  // beams of one scan
  std::size_t max_nodes = 20000;
  std::size_t max_factor_entries = 2'000'000;  // the pose graph's factor (12 bytes each)
  std::size_t max_submaps = 1024;
  std::size_t submap_bytes = 64u << 20;  // the finished submaps' ring
  std::size_t precomputed_slots = 6;
  std::size_t precomputed_cells = 1u << 20;  // per pyramid level
};

// Checks the parameters; an empty string when they are usable, else which one and why.
[[nodiscard]] const char* check_slam_params(const SlamParams& p);

struct LaserScan {
  core::TimeNs stamp = 0;
  const float* ranges = nullptr;
  std::size_t count = 0;
  double angle_min = 0.0, angle_increment = 0.0;
  double no_return_range = 0.0;  // readings at or above this are no return (0: none)
  double sensor_x = 0.0;         // the lidar ahead of the robot's origin
  core::Pose2 odom{};
  bool has_odom = false;
};

struct SlamCounters {
  std::uint64_t scans = 0, matched = 0, rejected_matches = 0, gated_still = 0,
                recovery_searches = 0, odometry_disagreements = 0;
  std::uint64_t empty_scans = 0, invalid_readings = 0, time_backwards = 0, odom_jumps = 0,
                odom_catch_ups = 0;
  std::uint64_t nodes = 0, submaps = 0, recycled_submaps = 0, graph_full = 0;
  std::uint64_t loop_searches = 0, loop_closures = 0, optimisations = 0, precompute_misses = 0;
  std::uint64_t factor_full = 0;  // optimisations refused: the factor outgrew its capacity
  std::uint64_t factor_peak = 0;  // the largest factor so far (entries)
};

struct ScanResult {
  core::Pose2 local{};       // in the local (odometry-like, drift-accumulating) frame
  core::Pose2 global{};      // map frame: the newest correction applied
  long node = -1;            // the node this scan became, or -1
  long reference_node = -1;  // the newest node at or before this scan
  core::Pose2 from_reference{};
  float score = 0.0F;
  bool matched = false;
};

class Slam2D {
 public:
  Slam2D();
  ~Slam2D();
  Slam2D(const Slam2D&) = delete;
  Slam2D& operator=(const Slam2D&) = delete;

  [[nodiscard]] bool init(const SlamParams& params);
  // Real-time: one scan. Never allocates.
  ScanResult add_scan(const LaserScan& scan);
  // Background: loop-closure searches for the pending nodes and, when due (or forced), the
  // optimisation. max_searches > 0 bounds the searches of one call (the batch goes on at the
  // next). Returns true when the graph changed.
  bool run_background(bool force_optimize, std::size_t max_searches = 0);
  // Map-frame pose of a scan after the latest optimisation (its reference node's pose and the
  // local motion since).
  [[nodiscard]] core::Pose2 pose_of(const ScanResult& r) const;
  [[nodiscard]] const SlamCounters& counters() const { return counters_; }
  [[nodiscard]] core::Pose2 map_from_local() const { return correction_.load(); }
  [[nodiscard]] std::size_t node_count() const;
  // Every finished and active submap drawn into one map-frame occupancy image (for map files).
  struct MapImage {
    int width = 0, height = 0;
    double resolution = 0.05, origin_x = 0.0, origin_y = 0.0;
  };
  // Renders probabilities into out (row-major, bottom row first; -1 unknown, else 0..100, the
  // highest any submap holds for the cell).
  void render(MapImage& info, std::int8_t* out, std::size_t capacity) const;
  [[nodiscard]] MapImage map_extent(double resolution) const;
  [[nodiscard]] std::size_t arena_bytes() const { return arena_.bytes(); }

 private:
  struct Impl;
  core::Arena arena_{"slam"};
  std::unique_ptr<Impl> impl_;
  SlamCounters counters_{};
  core::SeqLock<core::Pose2> correction_{};
};

// The robot's map-frame pose as the estimator last published it.
class SlamPoseSource final : public hal::PoseSource {
 public:
  void publish(const core::Pose2& pose, core::TimeNs stamp) { value_.store({pose, stamp}); }
  [[nodiscard]] core::Status read(hal::PoseEstimate& out) override;

 private:
  core::SeqLock<hal::PoseEstimate> value_{};
};

}  // namespace strider::perception
