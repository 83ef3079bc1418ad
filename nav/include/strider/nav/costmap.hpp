#pragma once
// Layered 2D costmap in the usual convention: 0 free, 1..252 inflated, 253 inscribed, 254
// lethal, 255 unknown. Layers: static (a mapped or loaded map), obstacle (live scans, marking
// and ray-cast clearing), semantic (stairs lethal unless the robot climbs them; doors as
// passable openings), then inflation from the lethal cells of the combined layers.
//
// Inflation runs an exact Euclidean distance transform (Felzenszwalb-Huttenlocher, two 1D
// passes) over only the changed region plus one cap radius, and reads costs from a table
// indexed by squared cell distance. The distance field it leaves behind (metres to the
// nearest lethal cell, capped) is what the local planner looks up once per pose.
//
// Cells live on one global lattice (origin, resolution). A global costmap covers a fixed
// window of it; a rolling costmap's window follows the robot and stores cell (gx, gy) at
// (gx mod nx, gy mod ny), so a move only clears the slices that enter the window.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "strider/core/arena.hpp"
#include "strider/core/fixed_vector.hpp"

namespace strider::nav {

inline constexpr std::uint8_t kCostFree = 0;
inline constexpr std::uint8_t kCostMaxInflated = 252;
inline constexpr std::uint8_t kCostInscribed = 253;
inline constexpr std::uint8_t kCostLethal = 254;
inline constexpr std::uint8_t kCostUnknown = 255;

// Semantic layer values.
inline constexpr std::uint8_t kSemanticNone = 0;
inline constexpr std::uint8_t kSemanticPassable = 1;  // a door opening: unknown counts as free
inline constexpr std::uint8_t kSemanticLethal = 2;    // stairs the robot cannot climb

struct InflationParams {
  double inscribed_radius = 0.25;   // m, the footprint's inscribed circle
  double inflation_radius = 0.55;   // m, beyond it the cost is 0
  double cost_scaling_factor = 10;  // 1/m, exponential decay past the inscribed radius
  double distance_cap = 1.6;        // m, the distance field's range (>= inflation radius)
};

struct CostmapParams {
  double resolution = 0.05;
  double origin_x = 0.0, origin_y = 0.0;  // world position of lattice cell (0, 0)'s corner
  int nx = 200, ny = 200;                 // window size in cells
  bool rolling = false;
  // Unknown cells of the static layer stay unknown (global map) or count as free (a local
  // map, whose planner drives into what the global planner allowed).
  bool unknown_is_free = false;
  InflationParams inflation{};
};

struct CellBox {  // half-open [x0, x1) x [y0, y1) in lattice cells
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  [[nodiscard]] bool empty() const { return x1 <= x0 || y1 <= y0; }
  void add(int x, int y) {
    if (empty()) {
      *this = {x, y, x + 1, y + 1};
      return;
    }
    x0 = x < x0 ? x : x0;
    y0 = y < y0 ? y : y0;
    x1 = x + 1 > x1 ? x + 1 : x1;
    y1 = y + 1 > y1 ? y + 1 : y1;
  }
  void add(const CellBox& b) {
    if (b.empty()) return;
    add(b.x0, b.y0);
    add(b.x1 - 1, b.y1 - 1);
  }
};

class Costmap {
 public:
  [[nodiscard]] bool init(core::Arena& arena, const CostmapParams& p);

  // Lattice geometry.
  [[nodiscard]] int cell_x(double x) const {
    return static_cast<int>(std::floor((x - p_.origin_x) / p_.resolution));
  }
  [[nodiscard]] int cell_y(double y) const {
    return static_cast<int>(std::floor((y - p_.origin_y) / p_.resolution));
  }
  [[nodiscard]] double world_x(int gx) const { return p_.origin_x + (gx + 0.5) * p_.resolution; }
  [[nodiscard]] double world_y(int gy) const { return p_.origin_y + (gy + 0.5) * p_.resolution; }
  [[nodiscard]] double resolution() const { return p_.resolution; }
  [[nodiscard]] int nx() const { return p_.nx; }
  [[nodiscard]] int ny() const { return p_.ny; }
  [[nodiscard]] int window_x() const { return ox_; }  // lattice cell of the window's corner
  [[nodiscard]] int window_y() const { return oy_; }
  [[nodiscard]] CellBox window() const { return {ox_, oy_, ox_ + p_.nx, oy_ + p_.ny}; }
  [[nodiscard]] bool contains(int gx, int gy) const {
    return gx >= ox_ && gy >= oy_ && gx < ox_ + p_.nx && gy < oy_ + p_.ny;
  }
  [[nodiscard]] std::size_t index(int gx, int gy) const {
    int ix = gx - ox_, iy = gy - oy_;
    if (p_.rolling) {
      ix = mod(gx, p_.nx);
      iy = mod(gy, p_.ny);
    }
    return static_cast<std::size_t>(iy) * static_cast<std::size_t>(p_.nx) +
           static_cast<std::size_t>(ix);
  }
  // Cells x0 .. x1 - 1 of row gy (all in the window) as runs that sit side by side in
  // storage: one, or two where a rolling map's row wraps. f(storage index, first gx, count).
  template <typename F>
  void for_row_runs(int gy, int x0, int x1, F&& f) const {
    const std::size_t i0 = index(x0, gy);
    const auto col = static_cast<int>(i0 % static_cast<std::size_t>(p_.nx));
    const int n = x1 - x0;
    const int first = n < p_.nx - col ? n : p_.nx - col;
    f(i0, x0, first);
    if (first < n) f(i0 - static_cast<std::size_t>(col), x0 + first, n - first);
  }
  [[nodiscard]] const CostmapParams& params() const { return p_; }

  // Rolling maps: centre the window on (x, y). Cells that leave are forgotten (no copy).
  void move_to(double x, double y);

  // Layers. Writes mark the region dirty; update() recomputes the costs there.
  void set_static(int gx, int gy, std::uint8_t v);  // kCostFree, kCostLethal or kCostUnknown
  void set_semantic(int gx, int gy, std::uint8_t v);
  void clear_semantic();
  // Obstacle layer: a hit marks its cell lethal; the ray from the sensor to it (or to
  // `clear_range` for a return without a hit) clears the cells on the way.
  void mark(int gx, int gy);
  void clear_ray(int sx, int sy, int ex, int ey, bool include_end);
  // One sensor sweep's rays at once, in Nav2's obstacle-layer order: every ray clears, then
  // every hit marks, so a hit is not undone by a neighbouring ray of the same sweep and the
  // result does not depend on the points' order. A ray from one origin cell to one end cell
  // is traced once per sweep (a dense lidar sends thousands of points into the same cells).
  enum class RayEnd : std::uint8_t {
    kKeep,   // a ray cut at its range: its end cell says nothing
    kClear,  // seen through (a floor return): the end cell clears too
    kMark,   // a hit: the end cell marks, after the sweep's clearing
  };
  void begin_sweep();
  void sweep_ray(int sx, int sy, int ex, int ey, RayEnd end);
  void end_sweep();  // the marks land
  [[nodiscard]] std::uint64_t sweep_rays_traced() const { return rays_traced_; }
  [[nodiscard]] std::uint64_t sweep_rays_merged() const { return rays_merged_; }
  // Forget the obstacle layer within `radius` of (x, y), outside the robot's own disc: the
  // recovery "clear around the robot".
  void clear_obstacles_around(double x, double y, double radius);

  // Recomputes the combined cost and inflation over the dirty region; returns the region
  // whose costs were written (empty when nothing changed).
  CellBox update();
  // Everything, as after a reset.
  CellBox update_all();

  // The cost array; for a fixed (not rolling) map row-major over the window.
  [[nodiscard]] const std::uint8_t* costs() const { return cost_.data(); }
  [[nodiscard]] std::uint8_t cost(int gx, int gy) const {
    return contains(gx, gy) ? cost_[index(gx, gy)] : kCostUnknown;
  }
  [[nodiscard]] std::uint8_t cost_at(double x, double y) const {
    return cost(cell_x(x), cell_y(y));
  }
  // Metres to the nearest lethal cell, capped at distance_cap; outside the window: 0.
  [[nodiscard]] float distance(int gx, int gy) const {
    if (!contains(gx, gy)) return 0.0F;
    return dist_[index(gx, gy)];
  }
  [[nodiscard]] float distance_at(double x, double y) const {
    return distance(cell_x(x), cell_y(y));
  }
  [[nodiscard]] std::uint8_t static_value(int gx, int gy) const {
    return contains(gx, gy) ? static_[index(gx, gy)] : kCostUnknown;
  }
  [[nodiscard]] std::uint8_t semantic_value(int gx, int gy) const {
    return contains(gx, gy) ? semantic_[index(gx, gy)] : kSemanticNone;
  }
  [[nodiscard]] std::uint8_t obstacle_value(int gx, int gy) const {
    return contains(gx, gy) ? obstacle_[index(gx, gy)] : kCostUnknown;
  }
  // The cost an obstacle at `d` metres gives (the inflation table).
  [[nodiscard]] std::uint8_t cost_for_distance(double d) const;

  [[nodiscard]] std::uint64_t updates() const { return updates_; }
  [[nodiscard]] std::uint64_t cells_inflated() const { return cells_inflated_; }
  // Rows of the distance transform finished by the near-source passes (a cluttered row) and
  // by the lower envelope (docs/navigation.md, "Inflation").
  [[nodiscard]] std::uint64_t rows_near() const { return rows_near_; }
  [[nodiscard]] std::uint64_t rows_envelope() const { return rows_envelope_; }

 private:
  static int mod(int a, int n) {
    const int r = a % n;
    return r < 0 ? r + n : r;
  }
  void touch(int gx, int gy) { dirty_.add(gx, gy); }
  CellBox clip(CellBox b) const;
  void forget(int gx, int gy);
  void combine(const CellBox& b);
  void inflate(const CellBox& write, const CellBox& sources);
  void edt_1d(const std::int32_t* f, int n, std::int32_t* d);
  [[nodiscard]] bool edt_near(const std::int32_t* f, int n, std::int32_t* d) const;  // rows_near_
  void clear_cells(int sx, int sy, int ex, int ey);  // the ray without its end cell
  void clear_cell(std::size_t i, int gx, int gy) {
    std::uint8_t& c = obstacle_[i];
    if (c == kCostFree) return;
    c = kCostFree;
    touch(gx, gy);
  }

  CostmapParams p_{};
  int ox_ = 0, oy_ = 0;
  int cap_cells_ = 0;
  core::FixedVector<std::uint8_t> static_;
  core::FixedVector<std::uint8_t> obstacle_;
  core::FixedVector<std::uint8_t> semantic_;
  core::FixedVector<std::uint8_t> base_;  // combined layers before inflation
  core::FixedVector<std::uint8_t> cost_;
  core::FixedVector<float> dist_;
  core::FixedVector<std::int32_t> d2_;      // squared cell distance scratch over the EDT region
  core::FixedVector<std::int32_t> line_d_;  // 1D EDT scratch
  core::FixedVector<std::int64_t> line_f_;  // the envelope's f[v] + v^2
  core::FixedVector<std::int64_t> line_s_;  // and where each parabola's interval starts
  core::FixedVector<int> line_v_;
  core::FixedVector<std::size_t> col_;          // storage offsets of the EDT region's columns
  core::FixedVector<std::size_t> row_;          // and rows (relative to its first)
  core::FixedVector<std::uint8_t> cost_table_;  // by squared cell distance
  core::FixedVector<float> dist_table_;         // metres, capped, by squared cell distance
  // Sweep batching: per cell the batch that traced a ray to it (shifted, low bit: its end
  // cleared) and the sweep that marked it; the sweep's marks, as lattice cells.
  core::FixedVector<std::uint32_t> ray_stamp_;
  core::FixedVector<std::uint32_t> mark_stamp_;
  struct Cell {
    int x, y;
  };
  core::FixedVector<Cell> marks_;
  std::uint32_t batch_ = 0, sweep_ = 0;
  int batch_sx_ = 0, batch_sy_ = 0;  // the batch's origin cell
  bool batch_open_ = false;
  std::uint64_t rays_traced_ = 0, rays_merged_ = 0;
  CellBox dirty_{};
  std::uint64_t updates_ = 0;
  std::uint64_t cells_inflated_ = 0;
  std::uint64_t rows_near_ = 0, rows_envelope_ = 0;
};

}  // namespace strider::nav
