#pragma once
// Door and stair detection on the rolling grid, once per chunk (docs/perception.md):
//  1. each voxel is classed from its plane fits (computed by the grid only for voxels whose
//     neighbourhood changed);
//  2. the classes are projected onto the chunk's N_x x N_y ground grid: the vertical histogram
//     (vertical voxels per column) and the horizontal one as the floor and the tread height;
//  3. a Radon transform of the vertical histogram gives the dominant wall direction, and both
//     histograms are resampled so that walls run along the rows or the columns;
//  4. matched filters built at init: doors as the negative of a top-hat on the vertical
//     histogram (wall, door-width gap, wall) and a box-car on the floor seen through the gap on
//     both sides; stairs as alternating riser / tread rows with a box-car on the treads,
//     checked for a regular rise and run over the flight's width;
//  5. geometric-mean fusion, a threshold, non-maximum suppression and the way back to the world
//     frame.
// StructureMap keeps the world-frame list; StructureLabeler writes the labels into the point
// ring. Everything is sized at init.
#include <cstddef>
#include <cstdint>

#include "strider/core/arena.hpp"
#include "strider/core/time.hpp"
#include "strider/perception/rolling_grid.hpp"
#include "strider/perception/static_grid.hpp"

namespace strider::perception {

class StreamMap;

enum class VoxelClass : std::uint8_t { kOther = 0, kHorizontal, kVertical };

// The voxel's own fit where it is planar (fine detail such as a tread), else the smallest
// neighbourhood fit that is.
[[nodiscard]] VoxelClass classify_voxel(const RollingGrid::Node& node);

// Point labels written into the ring's M1 array.
enum PointLabel : std::uint8_t { kLabelNone = 0, kLabelDoor = 1, kLabelStairs = 2 };

struct StructureParams {
  // Histograms.
  double floor_max_z = 0.06;  // m: a horizontal voxel below this is floor
  double wall_full = 0.6;     // m of vertical surface in a column that count as a full wall
  // Radon transform: coarse step over [0, 90) degrees, then a fine search around the best.
  double radon_coarse_deg = 3.0;
  double radon_fine_deg = 0.5;
  // Doors.
  double door_min_width = 0.7, door_max_width = 1.2;  // m, the opening
  double door_jamb = 0.4;  // m of wall needed on both sides of the opening
  // Door walls are taller than furniture: their vertical surface reaches this high (m).
  double door_wall_height = 1.4;
  double door_clearance = 0.6;    // m either side of the wall line that must hold nothing vertical
  double door_floor_depth = 0.6;  // m beyond the wall band searched for floor, on both sides
  double door_threshold = 0.75;   // fused score in [0, 1]
  // Stairs.
  double rise_min = 0.13, rise_max = 0.22;  // m
  double run_min = 0.22, run_max = 0.35;    // m
  std::uint32_t stair_min_steps = 5;
  // A flight whose top runs out of what was observed (the grid's edge, unseen space) shows
  // fewer steps than it has; this many are enough there. A stack of boxes ends in view.
  std::uint32_t stair_min_steps_open = 4;
  double stair_min_width = 0.5;  // m of treads that follow the riser pattern side by side
  double stair_threshold = 0.6;  // fused score in [0, 1]
  // Shared.
  double nms_radius = 0.5;    // m between two detections of one chunk
  double merge_radius = 0.6;  // m: a detection this close to a known door is the same door
  std::uint32_t max_doors = 128, max_stairs = 32;  // world-frame list capacity
};

struct ColumnStats {
  std::uint8_t vertical = 0;      // vertical voxels above the cell
  std::uint8_t vertical_top = 0;  // layers up to the highest vertical voxel (0: none)
  // The horizontal voxels, in the two forms the filters read:
  std::uint8_t floor = 0;      // 1: a horizontal voxel at floor level
  std::int16_t tread_mm = -1;  // height of the highest horizontal voxel above the floor; -1 none
};

struct DoorCandidate {
  double x = 0, y = 0, yaw = 0;  // centre of the opening, yaw along the wall
  double width = 0;
  double score = 0;
};

struct StairCandidate {
  double x = 0, y = 0;  // centre of the observed footprint
  double yaw = 0;       // ascending direction
  std::uint32_t steps = 0;
  double rise = 0, run = 0, width = 0, length = 0;
  bool open = false;     // the top ran out of the rolling grid
  bool refuted = false;  // (not a flight) a regular pattern that ends in view too soon
  double score = 0;
};

struct DetectorCounters {
  std::uint64_t chunks = 0;
  std::uint64_t door_candidates = 0;
  std::uint64_t stair_components = 0;    // groups of raised treads looked at
  std::uint64_t stair_candidates = 0;    // accepted flights
  std::uint64_t stair_few_steps = 0;     // riser patterns too short (box stacks)
  std::uint64_t stair_irregular = 0;     // rise or run off the configured range or irregular
  std::uint64_t stair_narrow = 0;        // pattern not repeated over the minimum width
  std::uint64_t candidates_dropped = 0;  // a chunk's candidate list was full
};

class StructureDetector {
 public:
  static constexpr std::size_t kMaxCandidates = 32;

  // The rolling grid's shape: nx x ny columns of nz voxels, the lowest starting at z_min (m).
  [[nodiscard]] bool init(core::Arena& arena, const StructureParams& params, int nx, int ny, int nz,
                          double voxel, double z_min);

  // Steps 1-2 from a rolling grid (every occupied voxel is read; fits are the grid's).
  void build_histograms(const RollingGrid& grid);
  // Or set by hand (tests): the world position of column (0, 0)'s corner, then the columns.
  void set_origin(double x0, double y0) {
    x0_ = x0;
    y0_ = y0;
  }
  void clear_histograms();
  ColumnStats& column(int ix, int iy) { return cols_[static_cast<std::size_t>(iy) * nx_ + ix]; }
  // Steps 3-5; candidates in the world frame.
  void detect();

  [[nodiscard]] double wall_angle() const { return theta_; }  // rad, in [0, pi/2)
  [[nodiscard]] const DoorCandidate* doors() const { return doors_; }
  [[nodiscard]] std::size_t door_count() const { return n_doors_; }
  [[nodiscard]] const StairCandidate* stairs() const { return stairs_; }
  [[nodiscard]] std::size_t stair_count() const { return n_stairs_; }
  // Places that showed a short riser pattern ending in view: not flights.
  [[nodiscard]] const StairCandidate* refuted() const { return refuted_; }
  [[nodiscard]] std::size_t refuted_count() const { return n_refuted_; }
  [[nodiscard]] const DetectorCounters& counters() const { return counters_; }
  [[nodiscard]] std::size_t bytes() const { return bytes_; }
  // The door filter bank: opening widths in cells (built once from the configuration).
  [[nodiscard]] const int* door_widths() const { return widths_; }
  [[nodiscard]] int door_width_count() const { return n_widths_; }
  // The wall direction search alone (exposed for the accuracy test): rad in [0, pi/2).
  [[nodiscard]] double radon_direction();

 private:
  struct Component;
  void rotate();
  void find_doors();
  void find_stairs();
  // The direction the group in queue_[0, n) rises along, when steep enough and off the walls.
  bool own_slope(std::size_t n, double& phi) const;
  // Climbs the group along direction phi (rad, rotated grid frame).
  bool analyse_flight(const Component& c, double phi, StairCandidate& out);
  void to_world(double a, double b, double& x, double& y) const;
  double radon_score(double theta) const;
  [[nodiscard]] std::size_t ridx(int a, int b) const {
    return static_cast<std::size_t>(b) * static_cast<std::size_t>(m_) + static_cast<std::size_t>(a);
  }

  StructureParams p_{};
  int nx_ = 0, ny_ = 0, m_ = 0;
  double voxel_ = 0.1, z_min_ = -0.05, z_top_ = 1.45;
  double x0_ = 0, y0_ = 0, theta_ = 0;
  ColumnStats* cols_ = nullptr;
  // Non-empty vertical cells for the Radon transform: position and weight.
  float* wall_x_ = nullptr;
  float* wall_y_ = nullptr;
  float* wall_w_ = nullptr;
  std::size_t n_wall_ = 0;
  float* radon_bins_ = nullptr;
  int radon_nbins_ = 0;
  // Rotated grid (M x M and the void cell): wall strength (tall walls only), any vertical
  // surface, floor, tread height, 1 where the source column is inside the rolling grid.
  float* r_wall_ = nullptr;
  float* r_vert_ = nullptr;
  float* r_floor_ = nullptr;
  std::int16_t* r_tread_ = nullptr;
  std::uint8_t* r_in_ = nullptr;
  // Door filter work arrays: prefix sums along a line of the dilated maps, and the best score.
  float* pre_line_ = nullptr;
  float* pre_clear_ = nullptr;
  float* pre_floor_a_ = nullptr;
  float* pre_floor_b_ = nullptr;
  float* best_ = nullptr;
  std::uint8_t* best_w_ = nullptr;
  std::uint8_t* line_wall_ = nullptr;  // per line: a tall wall on it
  int widths_[16] = {};
  int n_widths_ = 0;
  // Stair work arrays.
  std::int32_t* label_ = nullptr;
  std::int32_t* queue_ = nullptr;
  std::int16_t* row_vals_ = nullptr;
  std::int16_t* profile_ = nullptr;
  float* profile_v_ = nullptr;

  DoorCandidate doors_[kMaxCandidates];
  std::size_t n_doors_ = 0;
  StairCandidate stairs_[kMaxCandidates];
  std::size_t n_stairs_ = 0;
  StairCandidate refuted_[kMaxCandidates];
  std::size_t n_refuted_ = 0;
  DetectorCounters counters_;
  std::size_t bytes_ = 0;
};

struct Door {
  double x = 0, y = 0, yaw = 0, width = 0, score = 0;
  core::TimeNs first_seen = 0, last_seen = 0;
  std::uint32_t chunks = 0;  // chunks that found it
  double weight = 0;         // sum of the scores merged into the position
};

struct Stairs {
  double x = 0, y = 0, yaw = 0;
  std::uint32_t steps = 0;
  double rise = 0, run = 0, width = 0, length = 0, score = 0;
  core::TimeNs first_seen = 0, last_seen = 0;
  std::uint32_t chunks = 0;
  bool open_only = false;           // every view of it ended at a chunk's edge
  std::uint8_t sensors = 0;         // kSeenByLidar | kSeenByCamera
  std::uint32_t camera_frames = 0;  // camera detections merged into it
};
inline constexpr std::uint8_t kSeenByLidar = 1;
inline constexpr std::uint8_t kSeenByCamera = 2;
// A flight counts (for the planner and the report) once the lidar saw it or the camera found
// it in min_camera_frames frames: one frame's false positive does not block a corridor.
[[nodiscard]] inline bool confirmed(const Stairs& s, std::uint32_t min_camera_frames) {
  return (s.sensors & kSeenByLidar) != 0 || s.camera_frames >= min_camera_frames;
}

// The world-frame list: a structure found by several chunks is one entry, refined each time.
class StructureMap {
 public:
  [[nodiscard]] bool init(core::Arena& arena, const StructureParams& params);
  // Merges a chunk's candidates; returns how many entries were added or refined. Their
  // indices are in changed_doors() / changed_stairs() until the next call.
  std::size_t update(const StructureDetector& d, core::TimeNs now);
  // Merges a flight another sensor found (world frame, `sensor` one of kSeenBy*): the same
  // flight (its centre inside a known footprint grown by half a metre, or the known centre
  // inside its footprint with headings within 30°) gains the sensor's tag; otherwise it is a
  // new entry. A flight the lidar has not seen
  // takes the running mean of the camera's estimates; the lidar's own geometry always wins.
  // Returns the entry's index, or -1 when the list is full (counted in full_drops()).
  int merge(const Stairs& c, std::uint8_t sensor, core::TimeNs now);
  // After update(): drops the flights only the camera saw whose centre lies inside the chunk
  // the lidar just searched (shrunk by `margin`) and that the lidar did not find there. The
  // lidar's geometry outranks a camera detection where both looked; elsewhere (beyond the
  // path, ahead of the robot) the camera's flights stand. Returns how many went.
  std::size_t refute_camera_only(const Box3& searched, double margin);
  [[nodiscard]] std::uint64_t camera_refuted() const { return camera_refuted_; }

  [[nodiscard]] const Door* doors() const { return doors_; }
  [[nodiscard]] std::size_t door_count() const { return n_doors_; }
  [[nodiscard]] const Stairs* stairs() const { return stairs_; }
  [[nodiscard]] std::size_t stair_count() const { return n_stairs_; }
  [[nodiscard]] const std::uint32_t* changed_doors() const { return changed_d_; }
  [[nodiscard]] std::size_t changed_door_count() const { return n_changed_d_; }
  [[nodiscard]] const std::uint32_t* changed_stairs() const { return changed_s_; }
  [[nodiscard]] std::size_t changed_stair_count() const { return n_changed_s_; }
  [[nodiscard]] std::uint64_t full_drops() const { return full_drops_; }
  [[nodiscard]] std::uint64_t refuted() const { return refuted_; }

 private:
  StructureParams p_{};
  Door* doors_ = nullptr;
  Stairs* stairs_ = nullptr;
  std::size_t n_doors_ = 0, n_stairs_ = 0;
  std::uint32_t changed_d_[StructureDetector::kMaxCandidates] = {};
  std::uint32_t changed_s_[StructureDetector::kMaxCandidates] = {};
  std::size_t n_changed_d_ = 0, n_changed_s_ = 0;
  std::uint64_t full_drops_ = 0;
  std::uint64_t refuted_ = 0;  // flights dropped by a later, complete view
  std::uint64_t camera_refuted_ = 0;
};

// The region whose points take a structure's label: a door's opening (the gap through the
// wall band, floor to door top) or a flight's footprint above the floor.
struct LabelRegion {
  double x = 0, y = 0, c = 1, s = 0;  // centre and heading (cos, sin)
  double along = 0, across = 0;       // half sizes
  double z_lo = 0, z_hi = 0;
  std::uint8_t label = kLabelNone;
  static LabelRegion of(const Door& d);
  static LabelRegion of(const Stairs& f);
  [[nodiscard]] bool contains(double px, double py, double pz) const {
    const double dx = px - x, dy = py - y;
    const double u = c * dx + s * dy, v = -s * dx + c * dy;
    return u >= -along && u <= along && v >= -across && v <= across && pz >= z_lo && pz <= z_hi;
  }
  [[nodiscard]] Box3 bounds() const;
};
[[nodiscard]] bool inside_door(const Door& d, double x, double y, double z);
[[nodiscard]] bool inside_stairs(const Stairs& s, double x, double y, double z);

// Writes the labels into the ring's M1 array for every stored point inside the structures the
// map just added or refined. A region's points are found through the static grid one coarse
// column at a time, so the work per call is bounded (like the rolling grid's refill).
class StructureLabeler {
 public:
  [[nodiscard]] bool init(core::Arena& arena, std::size_t max_jobs);
  void enqueue(const StructureMap& map, const StaticGrid& sg);
  // Looks at about `max_visits` stored points; true when every queued region is done.
  bool step(StreamMap& stream, std::uint64_t max_visits);
  [[nodiscard]] bool idle() const { return count_ == 0; }
  [[nodiscard]] std::uint64_t labelled() const { return labelled_; }
  [[nodiscard]] std::uint64_t visited() const { return visited_; }
  [[nodiscard]] std::uint64_t dropped() const { return dropped_; }

 private:
  struct Job {
    LabelRegion region;
    std::uint32_t lo[3], hi[3];  // static-grid cell range
    std::uint32_t cx, cy;        // next column
  };
  void push(const LabelRegion& r, const StaticGrid& sg);
  Job* jobs_ = nullptr;
  std::size_t cap_ = 0, first_ = 0, count_ = 0;
  std::uint64_t labelled_ = 0, visited_ = 0, dropped_ = 0;
};

}  // namespace strider::perception
