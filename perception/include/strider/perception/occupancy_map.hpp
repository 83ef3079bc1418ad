#pragma once
// Occupancy-grid mapping by ray casting with visit / occupied counters (the service-robot
// thesis' method): each point casts a 2D Bresenham ray from its sensor origin; every cell on
// the way is visited, the end cell visited and, for an obstacle point, occupied. The occupancy
// probability is occupied / visit (p_free = 1 - that), and the ternary map decides a cell
// occupied at p >= occupied_thresh, free at p <= free_thresh, unknown otherwise.
//
// The thesis' refinements, each switchable:
//  - local counters: a sweep (or keyframe) counts each cell once, occupied if any of its points
//    ended there, and is merged into the global counters at its end, so the rays of collinear
//    points through an occupied cell do not turn it free;
//  - visit threshold: a cell is decided only after `visit_threshold` visits;
//  - height thresholding: points below `floor_height` are floor, their end cell free;
//  - slope thresholding: a point whose local plane is near horizontal (|n_z| >= cos
//    slope_max) is floor too, whatever its height (ramps, a floor seen with a height error);
//  - Gaussian smoothing (3 x 3) of both counters before the ratio;
//  - Canny boundary restoration: edges of the probability image are forced occupied, closing
//    walls whose cells the thresholds left undecided.
// Endpoints are de-duplicated per sweep before casting. Keyframes (poses with map points, as a
// visual SLAM system exports them) are stored, so a batch of corrected poses after a loop
// closure rebuilds the counters from them. Everything is preallocated at init.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "strider/core/arena.hpp"
#include "strider/core/fixed_vector.hpp"
#include "strider/core/geometry.hpp"

namespace strider::perception {

// Ternary cell values, the costmap's convention.
inline constexpr std::uint8_t kMapFree = 0;
inline constexpr std::uint8_t kMapOccupied = 254;
inline constexpr std::uint8_t kMapUnknown = 255;

struct OccupancyParams {
  double resolution = 0.05;
  double origin_x = 0.0, origin_y = 0.0;  // world position of cell (0, 0)'s corner
  int nx = 400, ny = 400;
  double free_thresh = 0.196;  // map_server's defaults
  double occupied_thresh = 0.65;
  double max_range = 12.0;  // m; longer rays are cut here, their end not counted
  double max_height = 1.8;  // m: points above do not touch the 2D map (overhangs, ceiling)
  bool local_counters = true;
  bool use_visit_threshold = true;
  std::uint32_t visit_threshold = 5;
  bool height_threshold = true;
  double floor_height = 0.08;  // m
  bool slope_threshold = true;
  double slope_max_deg = 15.0;  // local plane within this of horizontal: floor
  bool smoothing = true;
  bool canny = true;
  double canny_low = 300.0, canny_high = 600.0;  // Sobel L1 on the probability image, 0..255
  std::size_t max_keyframes = 0;                 // 0: keyframes are not stored
  std::size_t max_keyframe_points = 0;
};

struct MapPoint {
  float x = 0, y = 0, z = 0;
  float normal_z = NAN;  // |z| of the local plane normal; NaN: unknown
};

// A map point in its keyframe's frame, with the local plane normal in that frame when known.
struct KeyframePoint {
  float x = 0, y = 0, z = 0;
  float nx = NAN, ny = NAN, nz = NAN;
};

struct KeyframePose {
  std::uint32_t id = 0;
  core::Pose3 pose{};
};

class OccupancyMapper {
 public:
  [[nodiscard]] bool init(core::Arena& arena, const OccupancyParams& p);

  // One sweep (a scan, a lidar revolution, a keyframe): points from one sensor origin.
  void begin_sweep(double ox, double oy, double oz);
  void add(const MapPoint& p);
  // A beam that returned nothing within `range`: the cells along it are seen free.
  void add_miss(double x, double y);
  void end_sweep();

  // Keyframes: points in the keyframe's frame, integrated at once and stored for rebuilds.
  [[nodiscard]] bool add_keyframe(std::uint32_t id, const core::Pose3& pose,
                                  const KeyframePoint* pts, std::size_t n);
  // A loop closure: corrected poses for stored keyframes; the counters are rebuilt from all of
  // them. Returns false when an id is not stored (nothing changes then).
  [[nodiscard]] bool correct_keyframes(const KeyframePose* poses, std::size_t n);

  // Recomputes the ternary map where counters changed since the last call (all of it when
  // `everything`), returning the cell box written, or an empty box.
  struct Box {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    [[nodiscard]] bool empty() const { return x1 <= x0 || y1 <= y0; }
  };
  Box compute(bool everything = false);
  // Clears counters and map (as before the first sweep), keeping stored keyframes.
  void reset();

  [[nodiscard]] int nx() const { return p_.nx; }
  [[nodiscard]] int ny() const { return p_.ny; }
  [[nodiscard]] const OccupancyParams& params() const { return p_; }
  [[nodiscard]] OccupancyParams& params() { return p_; }
  // Cell of a coordinate; far-off coordinates (a corrupt keyframe) clamp instead of
  // overflowing the conversion to int.
  [[nodiscard]] int cell_x(double x) const { return to_cell((x - p_.origin_x) / p_.resolution); }
  [[nodiscard]] int cell_y(double y) const { return to_cell((y - p_.origin_y) / p_.resolution); }
  [[nodiscard]] static int to_cell(double c) {
    return static_cast<int>(std::floor(std::clamp(c, -1e8, 1e8)));
  }
  [[nodiscard]] std::uint8_t at(int i, int j) const { return ternary_[idx(i, j)]; }
  [[nodiscard]] std::uint32_t visits(int i, int j) const { return visit_[idx(i, j)]; }
  [[nodiscard]] std::uint32_t occupied(int i, int j) const { return occ_[idx(i, j)]; }
  // Occupancy probability after smoothing (as the ternary map uses it); -1 when never visited.
  [[nodiscard]] float probability(int i, int j) const { return prob_[idx(i, j)]; }

  [[nodiscard]] std::uint64_t sweeps() const { return sweeps_; }
  [[nodiscard]] std::uint64_t rays() const { return rays_; }
  [[nodiscard]] std::uint64_t duplicates() const { return duplicates_; }  // endpoints merged
  [[nodiscard]] std::uint64_t outside() const { return outside_; }        // endpoints off the map
  [[nodiscard]] std::uint64_t rebuilds() const { return rebuilds_; }
  [[nodiscard]] std::size_t keyframes() const { return keyframes_.size(); }

 private:
  struct Keyframe {
    std::uint32_t id;
    core::Pose3 pose;
    std::size_t first, count;
  };
  [[nodiscard]] std::size_t idx(int i, int j) const {
    return static_cast<std::size_t>(j) * static_cast<std::size_t>(p_.nx) +
           static_cast<std::size_t>(i);
  }
  [[nodiscard]] bool inside(int i, int j) const {
    return i >= 0 && j >= 0 && i < p_.nx && j < p_.ny;
  }
  void cast(int ex, int ey, bool hit, bool count_end);
  void visit(std::size_t c, bool hit);
  void bump(std::size_t c, bool hit);
  void integrate_keyframe(const Keyframe& k);
  // Adds cells x0..x1 - 1, y0..y1 - 1 to the sweep's box (what its rays crossed).
  void grow(int x0, int y0, int x1, int y1);
  void restore_boundaries(const Box& b);

  OccupancyParams p_{};
  double slope_cos_ = 0.966;
  core::FixedVector<std::uint16_t> visit_;
  core::FixedVector<std::uint16_t> occ_;
  core::FixedVector<std::uint32_t> stamp_;      // sweep that last touched the cell (local counters)
  core::FixedVector<std::uint8_t> local_;       // this sweep: 1 visited, 2 hit
  core::FixedVector<std::uint32_t> end_stamp_;  // sweep that last ended a ray in the cell
  core::FixedVector<std::uint8_t> end_hit_;
  core::FixedVector<std::uint32_t> touched_;
  core::FixedVector<float> prob_;
  core::FixedVector<float> grad_;
  core::FixedVector<std::uint8_t> dir_;
  core::FixedVector<std::uint8_t> edge_;
  core::FixedVector<std::uint32_t> stack_;
  core::FixedVector<std::uint8_t> ternary_;
  core::FixedVector<Keyframe> keyframes_;
  core::FixedVector<KeyframePoint> kf_points_;
  std::uint32_t sweep_ = 0;
  int sx_ = 0, sy_ = 0;  // this sweep's origin cell
  double oz_ = 0.0;
  Box dirty_{};
  Box sweep_box_{};  // cells the open sweep's rays crossed; dirty at end_sweep
  std::uint64_t sweeps_ = 0, rays_ = 0, duplicates_ = 0, outside_ = 0, rebuilds_ = 0;
};

}  // namespace strider::perception
