#pragma once
// The rolling voxel array (SVArray): a fine dense grid over the current chunk, circular in x and
// y. Logical cell l maps to physical cell (l + origin) mod N, with one subtraction because both
// terms are below N. A roll changes the origin and frees exactly the nodes of the slices that
// left (found through the slice lists); the region that entered (R_new) is refilled from the
// static grid. Voxels keep exact integer moment sums (in 1/1000 voxel, relative to the voxel
// centre), so sums of neighbouring voxels give plane fits at several radii, and a voxel's fits
// are recomputed only when a voxel of its neighbourhood changed.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "strider/core/arena.hpp"
#include "strider/perception/params.hpp"
#include "strider/perception/plane_fit.hpp"
#include "strider/perception/static_grid.hpp"

namespace strider::perception {

struct VoxelMoments {
  std::uint32_t count = 0;
  std::int32_t s1[3] = {0, 0, 0};           // sum of offsets from the voxel centre
  std::int64_t s2[6] = {0, 0, 0, 0, 0, 0};  // xx, xy, xz, yy, yz, zz
};

struct RollingCounters {
  std::uint64_t rolls_x = 0, rolls_y = 0;
  std::uint64_t resets = 0;         // moves farther than the grid: rebuilt from scratch
  std::uint64_t clamped_moves = 0;  // moves cut to the alpha bound (finished next chunk)
  std::uint64_t slices_invalidated = 0;
  std::uint64_t refill_visited = 0;       // static-grid superset points looked at
  std::uint64_t refill_added = 0;         // of those, inside R_new
  std::uint64_t inventory_exhausted = 0;  // points not added: no node left
  std::uint64_t remove_misses = 0;        // removals of points the grid did not hold
  std::uint64_t fits = 0;                 // voxel fits computed (each covers every radius)
};

class RollingGrid {
 public:
  static constexpr std::uint32_t kNone = 0xFFFFFFFFU;
  static constexpr int kUnitsPerVoxel = 1000;
  static constexpr int kRadii = PlaneParams::kRadii;

  struct Node {
    VoxelMoments m;
    std::uint32_t cell = kNone;                     // physical cell; kNone while in the inventory
    std::uint32_t prev[3] = {kNone, kNone, kNone};  // slice lists: x, y, z
    std::uint32_t next[3] = {kNone, kNone, kNone};
    PlaneFit fit[kRadii];
    PlaneFit own;  // the voxel's own points
  };

  [[nodiscard]] bool init(core::Arena& arena, const GridExtent& g, std::uint32_t max_nodes,
                          double alpha, const PlaneParams& planes);

  // Moves the grid so its x-y middle is at (cx, cy): an x roll then a y roll, each bounded by
  // the alpha rule; a move the grid cannot overlap (or the first one) rebuilds it. Then R_new
  // is refilled from the static grid. Returns the number of cells that entered.
  std::uint32_t move_to(double cx, double cy, const StaticGrid& sg, const PointRing& ring);
  // Builds the grid from scratch with its logical origin at global cells (gx0, gy0).
  std::uint32_t rebuild(std::int64_t gx0, std::int64_t gy0, const StaticGrid& sg,
                        const PointRing& ring);

  // The same move in steps, so a chunk never stalls its thread: begin_move() rolls (O(slices))
  // and leaves R_new pending; refill_step() copies it from the static grid one coarse column at
  // a time until about `max_visits` superset points were looked at, and says when R_new is
  // complete. Live points meanwhile go in only where their coarse column is already done (the
  // others are still in the static grid and the refill will find them).
  std::uint32_t begin_move(double cx, double cy, const StaticGrid& sg);
  void begin_rebuild(std::int64_t gx0, std::int64_t gy0, const StaticGrid& sg);
  bool refill_step(const StaticGrid& sg, const PointRing& ring, std::uint64_t max_visits);

  // A cheap test the caller can make first: false means the point is certainly outside.
  [[nodiscard]] bool may_contain(double x, double y, double z) const {
    return active_ && x >= lo_[0] && x < hi_[0] && y >= lo_[1] && y < hi_[1] && z >= lo_[2] &&
           z < hi_[2];
  }
  // Live updates for a point entering or leaving the ring (scx, scy: its static-grid cell);
  // false when outside the grid or in a part of R_new not refilled yet.
  bool add(double x, double y, double z, std::uint32_t scx, std::uint32_t scy) {
    return update(x, y, z, scx, scy, +1);
  }
  bool remove(double x, double y, double z, std::uint32_t scx, std::uint32_t scy) {
    return update(x, y, z, scx, scy, -1);
  }

  // Fits every voxel whose neighbourhood changed since the last pass; returns how many.
  std::uint32_t update_fits();
  // The same in steps: begin_fits() takes the set of voxels to refit (later changes wait for
  // the next pass); fit_step() fits up to `max_fits` of them and says when all are done.
  void begin_fits();
  bool fit_step(std::uint32_t max_fits, std::uint32_t& fitted);
  // Fits every occupied voxel (the reference the reuse is checked against).
  std::uint32_t fit_all();

  // Logical access: lx in [0, nx), ly in [0, ny), lz in [0, nz); nullptr when empty.
  [[nodiscard]] const Node* node_at(int lx, int ly, int lz) const {
    const std::uint32_t n = heads_[phys_cell(lx, ly, lz)];
    return n == kNone ? nullptr : &nodes_[n];
  }
  [[nodiscard]] bool active() const { return active_; }
  [[nodiscard]] int nx() const { return n_[0]; }
  [[nodiscard]] int ny() const { return n_[1]; }
  [[nodiscard]] int nz() const { return n_[2]; }
  [[nodiscard]] double voxel() const { return voxel_; }
  [[nodiscard]] std::int64_t gx0() const { return g0_[0]; }
  [[nodiscard]] std::int64_t gy0() const { return g0_[1]; }
  [[nodiscard]] double z_min() const { return z_min_; }
  [[nodiscard]] int max_shift(int axis) const { return max_shift_[axis]; }
  [[nodiscard]] std::uint32_t nodes_used() const { return used_; }
  [[nodiscard]] std::uint32_t nodes_peak() const { return peak_; }
  [[nodiscard]] std::uint32_t inventory() const { return max_nodes_; }
  [[nodiscard]] std::uint32_t slice_count(int axis, int logical) const;
  [[nodiscard]] const RollingCounters& counters() const { return counters_; }
  [[nodiscard]] bool degraded() const { return degraded_; }
  [[nodiscard]] std::size_t bytes() const;
  // World box of the logical cells [lo, hi) in x and y (all of z).
  [[nodiscard]] Box3 box(int lx0, int lx1, int ly0, int ly1) const;
  // Checks the slice lists and heads against each other. O(grid).
  [[nodiscard]] bool check_invariants() const;

 private:
  struct Loc {
    int l[3];           // logical cell
    std::int32_t o[3];  // offset from the voxel centre in 1/kUnitsPerVoxel voxel
  };
  bool update(double x, double y, double z, std::uint32_t scx, std::uint32_t scy, int sign);
  void set_pending(const StaticGrid& sg);
  // Which band of R_new owns logical cell (lx, ly): 0 (x band), 1 (y band) or -1 (not new).
  [[nodiscard]] int band_of(int lx, int ly) const {
    if (lx >= new_x0_ && lx < new_x1_) return 0;
    if (ly >= new_y0_ && ly < new_y1_) return 1;
    return -1;
  }
  [[nodiscard]] bool locate(double x, double y, double z, Loc& loc) const;
  bool apply(const Loc& loc, int sign);
  void unlink(int axis, std::uint32_t n, std::uint32_t slice);
  void release(std::uint32_t n);
  void slices_of(std::uint32_t cell, std::uint32_t s[3]) const;
  void logical_of(std::uint32_t cell, int l[3]) const;
  [[nodiscard]] int phys(int axis, int l) const {
    int p = l + origin_[axis];
    if (p >= n_[axis]) p -= n_[axis];
    return p;
  }
  [[nodiscard]] std::uint32_t phys_cell(int lx, int ly, int lz) const {
    return (static_cast<std::uint32_t>(phys(1, ly)) * static_cast<std::uint32_t>(n_[0]) +
            static_cast<std::uint32_t>(phys(0, lx))) *
               static_cast<std::uint32_t>(n_[2]) +
           static_cast<std::uint32_t>(lz);
  }
  void roll(int axis, int d);
  void set_bounds();
  void free_slice(int axis, int p);
  void clear_all();

  void fit_node(Node& node, int lx, int ly, int lz);
  void dilate_seeds();

  int n_[3] = {0, 0, 0};
  double voxel_ = 0.1, inv_voxel_ = 10.0, units_per_m_ = 1e4;
  double z_min_ = 0;
  std::int64_t g0_[2] = {0, 0};  // global cell index (floor(x / voxel)) of logical cell 0
  int origin_[2] = {0, 0};       // physical index of logical cell 0
  double lo_[3] = {0, 0, 0}, hi_[3] = {0, 0, 0};  // world bounds with a voxel of margin
  int max_shift_[2] = {1, 1};
  int k_[kRadii] = {1, 2, 4};
  int k_max_ = 4;
  PlaneParams planes_{};
  PlaneParams own_planes_{};  // planes_ with the voxel's own flatness bound
  bool active_ = false;
  bool degraded_ = false;  // the inventory ran out: rebuilt at the next move
  // Entered region since the last refill, in logical cells: x in [new_x0, new_x1) over all y,
  // or y in [new_y0, new_y1) over all x.
  int new_x0_ = 0, new_x1_ = 0, new_y0_ = 0, new_y1_ = 0;
  // Pending refill: per band, the static-grid columns of its box (x-major) and the next one.
  bool pending_ = false;
  std::uint32_t col_hi_[2] = {0, 0}, col_next_[2] = {0, 0};
  std::uint32_t row_lo_[2] = {0, 0}, row_hi_[2] = {0, 0}, row_next_[2] = {0, 0};
  bool band_used_[2] = {false, false};
  // Pending fits: the next node index to look at.
  bool fitting_ = false;
  std::uint32_t fit_next_ = 0;

  std::uint32_t cells_ = 0;
  std::uint32_t* heads_ = nullptr;
  std::uint8_t* mask_ = nullptr;  // bit 0: changed, bit 1: refit itself, bit 2: dilated
  std::uint8_t* scratch_ = nullptr;
  std::uint64_t* colmask_ = nullptr;  // per x-y column: which z voxels have a node (nz <= 64)
  Node* nodes_ = nullptr;
  std::uint32_t max_nodes_ = 0;
  std::uint32_t* free_ = nullptr;  // inventory stack
  std::uint32_t free_top_ = 0;
  std::uint32_t used_ = 0, peak_ = 0;
  std::uint32_t* slice_head_[3] = {nullptr, nullptr, nullptr};
  RollingCounters counters_;
};

}  // namespace strider::perception
