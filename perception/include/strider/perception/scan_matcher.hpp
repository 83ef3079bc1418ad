#pragma once
// 2D scan matching against a probability grid: an exhaustive correlative search over a small
// window (the real-time matcher's robustness), a branch-and-bound search over a large one (loop
// closure and global localization, on precomputed max-pyramids) and a Levenberg-Marquardt
// refinement on the bicubic interpolation of the grid. All scratch memory comes from init.
#include <cstddef>
#include <cstdint>

#include "strider/core/arena.hpp"
#include "strider/perception/slam_grid.hpp"
#include "strider/perception/slam_types.hpp"

namespace strider::perception {

struct RefineWeights {
  double occupied = 1.0;      // the grid term, over all points together
  double translation = 10.0;  // pull towards the prior, per metre
  double rotation = 40.0;     // per radian
};

struct RefineResult {
  core::Pose2 pose{};
  double cost = 0.0;
  int iterations = 0;
};

// Points are in the robot frame; prior is where the pose is pulled to, start where LM begins.
[[nodiscard]] RefineResult refine_pose(const GridView& grid, const Point2f* pts, std::size_t n,
                                       const core::Pose2& prior, const core::Pose2& start,
                                       const RefineWeights& w, int max_iterations = 20);

// Mean matched probability of the points at pose (nearest cell), in [0.1, 0.9].
[[nodiscard]] float match_score(const GridView& grid, const Point2f* pts, std::size_t n,
                                const core::Pose2& pose);

struct SearchWindow {
  double linear = 0.1;   // +- metres in x and y
  double angular = 0.2;  // +- radians
  // The angular step moves a point this far away by one cell (0: the farthest point). A
  // shorter range takes coarser steps; the refinement after the search recovers the rest.
  double step_range = 0.0;
};

struct SearchResult {
  core::Pose2 pose{};
  float score = 0.0F;
  bool found = false;
};

// The angular step at which the farthest point moves by about one cell.
[[nodiscard]] double angular_step(double resolution, double max_range);

// A max-pyramid of one grid: level d holds, per cell, the maximum over the 2^d x 2^d block
// whose lower-left corner it is; every level is padded below by 2^(depth-1) - 1 cells.
class PrecomputedGrid {
 public:
  [[nodiscard]] bool init(core::Arena& arena, std::size_t max_cells_per_level, int depth);
  // False (and empty) when the grid does not fit the capacity.
  [[nodiscard]] bool build(const GridView& grid);
  [[nodiscard]] int depth() const { return depth_; }
  [[nodiscard]] const GridView& grid() const { return grid_; }
  [[nodiscard]] std::uint8_t at(int level, int ix, int iy) const {
    const int x = ix + pad_, y = iy + pad_;
    if (x < 0 || y < 0 || x >= pw_ || y >= ph_) return 0;
    return levels_[level][static_cast<std::size_t>(y) * static_cast<std::size_t>(pw_) +
                          static_cast<std::size_t>(x)];
  }
  [[nodiscard]] std::uint32_t source() const { return source_; }
  void set_source(std::uint32_t s) { source_ = s; }
  // The padded levels, for scoring without a bounds check where the caller knows the bounds.
  [[nodiscard]] const std::uint8_t* level(int d) const { return levels_[d]; }
  [[nodiscard]] int pad() const { return pad_; }
  [[nodiscard]] int padded_width() const { return pw_; }
  [[nodiscard]] int padded_height() const { return ph_; }

 private:
  static constexpr int kMaxDepth = 10;
  std::uint8_t* levels_[kMaxDepth] = {};
  std::size_t capacity_ = 0;
  int depth_ = 0, pad_ = 0, pw_ = 0, ph_ = 0;
  GridView grid_{};
  std::uint32_t source_ = 0xffffffffU;
};

struct MatcherLimits {
  std::size_t max_points = 400;         // points a search takes (more are subsampled evenly)
  std::size_t max_angles = 1201;        // angular candidates of one search
  std::size_t max_candidates = 200000;  // top-level branch-and-bound candidates
};

class CorrelativeMatcher {
 public:
  [[nodiscard]] bool init(core::Arena& arena, const MatcherLimits& limits);
  // Every cell offset and angle step of the window, scored on the grid, each candidate's score
  // scaled by exp(-(translation_penalty * dt^2 + rotation_penalty * dyaw^2)).
  [[nodiscard]] SearchResult search_window(const GridView& grid, const Point2f* pts, std::size_t n,
                                           const core::Pose2& prior, const SearchWindow& window,
                                           double translation_penalty, double rotation_penalty);
  // Branch and bound: the best pose of the window scoring at least min_score.
  [[nodiscard]] SearchResult search_bnb(const PrecomputedGrid& pre, const Point2f* pts,
                                        std::size_t n, const core::Pose2& prior,
                                        const SearchWindow& window, float min_score);
  [[nodiscard]] std::uint64_t truncated() const { return truncated_; }

 private:
  // The real-time window's half-width in cells (0.1 m at 0.05 m), the one sum_row serves;
  // other windows take sum_shifted.
  static constexpr int kRowHalf = 2;
  struct Candidate {
    float score;
    int angle;
    int ox, oy;
  };
  // Angular candidates each side of the prior and their step (the farthest point moves a cell).
  int angle_steps(const GridView& grid, const Point2f* pts, std::size_t n,
                  const SearchWindow& window, double& step);
  // Fills the discretised, rotated points per angle; returns the point count used.
  std::size_t discretise(const GridView& grid, const Point2f* pts, std::size_t n,
                         const core::Pose2& prior, int angles, double step);
  // Sorts each angle's points by where offsets of up to lin cells can move them on a
  // width x height grid whose cell (0, 0) is the points' (-pad, -pad): inside for every offset
  // (a flat index, no bounds check), off it for every offset (a constant score) or across its
  // edge (checked).
  void classify(int pad, int width, int height, int lin);
  // The sum of prob over angle a's points shifted by (ox, oy) on cells (width as classified).
  [[nodiscard]] float sum_shifted(const std::uint8_t* cells, int width, int angle, int ox, int oy,
                                  const PrecomputedGrid* pre, int level,
                                  const GridView* grid) const;
  // sum_shifted for ox = -kRowHalf .. kRowHalf at once into out[0 .. 2 kRowHalf] (a row of
  // the real-time window); the same sums, added in the same order.
  void sum_row(const GridView& grid, int angle, int oy, float* out) const;
  // The sums of the four shifts (ox, oy) + {0, half}^2 at a pyramid level, in sum_shifted's
  // order: out[dy * 2 + dx].
  void sum_quad(const PrecomputedGrid& pre, int level, int angle, int ox, int oy, int half,
                float* out) const;
  float score_level(const PrecomputedGrid& pre, int level, const Candidate& c) const;
  void branch(const PrecomputedGrid& pre, const Candidate& c, int level, int lin, float& best,
              Candidate& best_c) const;

  MatcherLimits limits_{};
  std::int32_t* cells_ = nullptr;   // [angle][point][2]
  std::int32_t* flat_ = nullptr;    // [angle][point]: padded flat index (classify_for)
  std::int32_t* inside_ = nullptr;  // [angle]: points inside for every offset
  std::int32_t* edge_ = nullptr;    // [angle]: points across the edge (in cells_, compacted)
  std::int32_t* off_ = nullptr;     // [angle]: points off the grid for every offset
  Candidate* candidates_ = nullptr;
  std::size_t points_ = 0;
  int angle_count_ = 0;
  double angle_step_ = 0.0;
  std::uint64_t truncated_ = 0;
};

struct TrackOptions {
  SearchWindow window{};
  bool search = true;                 // the correlative window first
  double translation_penalty = 10.0;  // on the window's scores, 1/m^2
  double rotation_penalty = 1.0;      // 1/rad^2
  RefineWeights weights{};
  float disagreement = 0.05F;  // the window's best beats the prior-pulled fit by this: trust it
};

struct TrackResult {
  core::Pose2 pose{};
  float score = 0.0F;
  bool disagreed = false;  // the prior (odometry) was overruled
};

// The real-time fit of a scan near a prior: the window's best pose seeds Levenberg-Marquardt
// pulled towards the prior (along a corridor the scan cannot tell, odometry can); when the
// window's best fits clearly better than that, the prior is wrong (a slip, a frozen encoder) and
// the fit is redone around the scan's own best.
[[nodiscard]] TrackResult track_scan(CorrelativeMatcher& matcher, const GridView& grid,
                                     const Point2f* pts, std::size_t n, const core::Pose2& prior,
                                     const TrackOptions& o);

}  // namespace strider::perception
