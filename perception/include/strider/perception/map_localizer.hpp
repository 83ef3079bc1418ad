#pragma once
// Localization on a prior map (a map_server map of an earlier run): global initialisation by
// branch and bound over the whole map and every heading, then scan-to-map tracking (the
// real-time correlative window and LM refinement, seeded by odometry) and, when the scans stop
// fitting (a pose jump, a kidnapped robot), the global search again. Fixed memory from init.
#include <cstddef>
#include <cstdint>

#include "strider/core/arena.hpp"
#include "strider/perception/scan_matcher.hpp"
#include "strider/perception/slam2d.hpp"

namespace strider::perception {

struct LocalizerParams {
  std::size_t max_points = 1200;
  double min_range = 0.1, max_range = 30.0;
  std::size_t track_points = 120;
  SearchWindow track_window{0.1, 0.35, 10.0};
  RefineWeights track_weights{};
  float min_track_score = 0.3F;  // a fit below this is a bad scan
  int lost_after = 5;            // consecutive bad scans: lost, search globally
  int global_every = 10;         // scans between global searches while lost
  std::size_t global_points = 120;
  int global_depth = 8;
  float min_global_score = 0.6F;
  double max_speed = 5.0, max_turn_rate = 6.0;
};

struct LocalizerCounters {
  std::uint64_t scans = 0, tracked = 0, bad_fits = 0, global_searches = 0, relocalisations = 0;
  std::uint64_t empty_scans = 0, odom_jumps = 0;
};

struct LocalizeResult {
  core::Pose2 pose{};
  bool localized = false;
  float score = 0.0F;
};

class MapLocalizer {
 public:
  // The map's 8-bit probability codes (slam_grid.hpp; row-major from the bottom row), copied.
  [[nodiscard]] bool init(const LocalizerParams& p, const GridView& map);
  LocalizeResult add_scan(const LaserScan& scan);
  // A known start (an operator's initial pose, a mission's start): tracked from there, the
  // global search only once the scans stop fitting.
  void set_pose(const core::Pose2& pose) {
    pose_ = pose;
    localized_ = true;
    bad_run_ = 0;
  }
  [[nodiscard]] const LocalizerCounters& counters() const { return counters_; }
  [[nodiscard]] bool localized() const { return localized_; }
  [[nodiscard]] std::size_t arena_bytes() const { return arena_.bytes(); }

 private:
  bool global_search(std::size_t n, const core::Pose2& odom_pose);
  core::Arena arena_{"localizer"};
  LocalizerParams p_{};
  GridView map_{};
  PrecomputedGrid pyramid_;
  CorrelativeMatcher track_, global_;
  Point2f* points_ = nullptr;
  Point2f* sparse_ = nullptr;
  bool localized_ = false, have_odom_ = false;
  int bad_run_ = 0;
  std::uint64_t lost_scans_ = 0;
  core::Pose2 pose_{}, last_odom_{};
  LocalizerCounters counters_{};
};

// Codes for a trinary map: occupied cells at the top probability, their 8 neighbours at 0.5
// (so the refinement has a slope to follow), free at the bottom, unknown 0.
void trinary_to_codes(const std::uint8_t* trinary, int width, int height, std::uint8_t occupied,
                      std::uint8_t free, std::uint8_t* codes);

}  // namespace strider::perception
