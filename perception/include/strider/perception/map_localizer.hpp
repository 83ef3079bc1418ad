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
  // The map's likelihood field (trinary_to_codes, before init): m.
  double field_sigma = 0.05;
  double min_range = 0.1, max_range = 30.0;
  std::size_t track_points = 120;
  SearchWindow track_window{0.1, 0.35, 10.0};
  RefineWeights track_weights{};
  float min_track_score = 0.3F;  // a fit below this is a bad scan
  int lost_after = 5;            // consecutive bad scans: lost, search globally
  int global_every = 10;         // scans between whole global searches while lost (sectors 0)
  // The global search in slices: the headings in global_sectors sectors, sectors_per_scan of
  // them per scan on the scan that started it (the robot stands meanwhile), the best kept;
  // 0: the whole search on one scan (offline use, where one call may take long).
  int global_sectors = 32;
  int sectors_per_scan = 0;
  // Or none in add_scan: the caller runs the search's sectors with search_step() (a background
  // task of the robot, with a budget of its own).
  bool search_in_background = false;
  // A kidnapped robot's scans can go on fitting a look-alike place (a corridor like the one it
  // was in), well enough not to count as bad. A fit that drops below verify_drop of its recent
  // level (or one every verify_every scans, 0: never) starts a global search while tracking
  // goes on; when the whole map's best pose fits that scan better than the tracked one by
  // verify_margin, and lies elsewhere, the robot is relocalised there.
  float verify_drop = 0.88F;
  int verify_every = 0;
  float verify_margin = 0.1F;
  double verify_distance = 0.3, verify_angle = 0.2;  // m, rad: closer is the same place
  // A search's sectors whose best comes within rival_window of the top are refined on the
  // whole scan; when one elsewhere fits within ambiguity_margin of the best, the place is
  // ambiguous (a look-alike corridor) and neither is taken.
  float rival_window = 0.15F;
  float ambiguity_margin = 0.05F;
  // An operator's pose (set_hint) is searched for within hint_linear m and hint_angular rad of
  // it, in hint_sectors sectors of heading; the robot is put where the scan fits best there
  // (min_track_score at least), whatever fits elsewhere.
  double hint_linear = 1.0, hint_angular = 0.5;
  int hint_sectors = 4;
  std::size_t global_points = 120;
  int global_depth = 8;
  float min_global_score = 0.6F;
  double max_speed = 5.0, max_turn_rate = 6.0;
};

struct LocalizerCounters {
  std::uint64_t scans = 0, tracked = 0, bad_fits = 0, global_searches = 0, relocalisations = 0;
  std::uint64_t empty_scans = 0, odom_jumps = 0;
  std::uint64_t lost_scans = 0;          // scans that arrived while lost
  std::uint64_t failed_searches = 0;     // whole searches that found no pose above the score
  std::uint64_t verifications = 0;       // global searches started while tracking
  std::uint64_t corrections = 0;         // of those, the ones that moved the robot elsewhere
  std::uint64_t unconfirmed = 0;         // better elsewhere on the searched scan, not on the newest
  std::uint64_t ambiguous_searches = 0;  // two places fitted about as well: none taken
  std::uint64_t operator_poses = 0;      // set_hint searches that put the robot there
  std::uint64_t refused_hints = 0;       // set_hint searches that found no fit near the pose
};

// Why the newest search ran: lost, a check of the tracked pose, or an operator's pose.
enum class SearchKind : std::uint8_t { kLost, kCheck, kHint };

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
    search_.active = false;
    score_level_ = 0.0F;
  }
  // An operator's pose (in the map frame, now): from the next scan on the robot is searched for
  // near it (hint_linear, hint_angular), lost or not, and put there when the scan fits. What
  // a person standing by the robot can tell where one scan cannot (a look-alike place).
  void set_hint(const core::Pose2& pose) {
    hint_ = pose;
    hint_pending_ = true;
  }
  // The search under way, max_sectors more of it (search_in_background); true when it ended by
  // moving the estimate (pose()).
  bool search_step(int max_sectors);
  [[nodiscard]] SearchKind search_kind() const { return search_.kind; }
  // A check under way because the fit dropped: the tracked pose may be a look-alike's.
  [[nodiscard]] bool in_doubt() const {
    return search_.active && search_.kind == SearchKind::kCheck && search_.dropped;
  }
  [[nodiscard]] bool searching() const { return search_.active; }
  [[nodiscard]] const core::Pose2& pose() const { return pose_; }
  [[nodiscard]] const LocalizerCounters& counters() const { return counters_; }
  [[nodiscard]] bool localized() const { return localized_; }
  [[nodiscard]] std::size_t arena_bytes() const { return arena_.bytes(); }

 private:
  // A global search under way: the scan it searches with, its odometry, the best so far.
  struct Search {
    bool active = false;
    SearchKind kind = SearchKind::kLost;
    bool dropped = false;  // kCheck: started by a drop of the fit, not by verify_every
    int next_sector = 0;
    std::size_t n = 0;       // points in snapshot_
    std::size_t sparse = 0;  // of them in sparse_ (branch and bound's)
    core::Pose2 odom{};
    core::Pose2 tracked{};  // kCheck: the tracked pose at the snapshot; kHint: the hint
    SearchResult best{};
  };
  void start_search(std::size_t n, SearchKind kind);
  [[nodiscard]] int sectors() const {
    return search_.kind == SearchKind::kHint ? p_.hint_sectors : p_.global_sectors;
  }
  [[nodiscard]] bool near(const core::Pose2& a, const core::Pose2& b) const;
  static constexpr int kMaxSectors = 64;
  static constexpr int kMaxRefined = 6;          // sectors' candidates refined on the whole scan
  static constexpr std::size_t kMinPoints = 20;  // fewer: an empty scan, nothing to fit
  SearchResult sector_best_[kMaxSectors];
  // Runs max_sectors more of the search; true when it finished and relocalised the robot.
  bool continue_search(int max_sectors);
  // The whole map (or the hint's window), the headings of sectors [first, last); the best kept
  // in search_.
  void search_sectors(int first, int last);
  // Refines the search's best on its scan; the pose now (moved by the odometry since), or
  // false when nothing fits.
  bool finish_search();
  core::Arena arena_{"localizer"};
  LocalizerParams p_{};
  GridView map_{};
  PrecomputedGrid pyramid_;
  CorrelativeMatcher track_, global_;
  Point2f* points_ = nullptr;
  Point2f* sparse_ = nullptr;
  Point2f* snapshot_ = nullptr;  // the searched scan's points
  std::size_t last_n_ = 0;       // points_ of the newest scan
  Search search_{};
  bool localized_ = false, have_odom_ = false, hint_pending_ = false;
  core::Pose2 hint_{};
  int bad_run_ = 0;
  int since_verify_ = 0;
  float score_level_ = 0.0F;  // the recent fits' level (an exponential average)
  std::uint64_t lost_scans_ = 0;
  core::Pose2 pose_{}, last_odom_{};
  LocalizerCounters counters_{};
};

// How a background global search is cut for a map of this size: a sector's branch and bound
// costs about in proportion to the map's cells (2.5 ms for 0.3 M cells on the development
// machine), so larger maps get finer sectors, one per slice (`global_sectors`, and what to
// pass search_step per slice).
struct SearchSlicing {
  int sectors = 32;
  int per_slice = 2;
};
[[nodiscard]] SearchSlicing search_slicing(const GridView& map);

// Codes for a trinary map (cells of `resolution` m): occupied cells at the top probability, a
// likelihood field around them (falling off as a Gaussian of the distance, sigma m: the
// refinement's slope), free at the bottom, unknown 0.
void trinary_to_codes(const std::uint8_t* trinary, int width, int height, std::uint8_t occupied,
                      std::uint8_t free, double resolution, double sigma, std::uint8_t* codes);

}  // namespace strider::perception
