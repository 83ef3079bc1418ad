#include "strider/nav/costmap.hpp"

#include <algorithm>
#include <cstdlib>
#include <limits>

#include "strider/core/grid_line.hpp"

namespace strider::nav {

namespace {
constexpr std::uint8_t kNoInfo = kCostUnknown;  // obstacle layer: never seen
// No source within the cap: beyond every squared distance the tables hold, with room to add
// a squared offset within the cap without overflow.
constexpr std::int32_t kFarSq = 1 << 30;
// Passes of the near-source search before a row goes to the lower envelope instead.
constexpr int kNearPasses = 3;
}  // namespace

bool Costmap::init(core::Arena& arena, const CostmapParams& p) {
  if (p.nx <= 0 || p.ny <= 0 || !(p.resolution > 0.0) ||
      p.inflation.inflation_radius < p.inflation.inscribed_radius) {
    return false;
  }
  p_ = p;
  p_.inflation.distance_cap = std::max(p.inflation.distance_cap, p.inflation.inflation_radius);
  cap_cells_ = static_cast<int>(std::ceil(p_.inflation.distance_cap / p.resolution));
  const auto n = static_cast<std::size_t>(p.nx) * static_cast<std::size_t>(p.ny);
  const auto line = static_cast<std::size_t>(std::max(p.nx, p.ny)) + 1;
  // By squared cell distance up to the cap's, and one entry past it.
  const auto table =
      static_cast<std::size_t>(cap_cells_) * static_cast<std::size_t>(cap_cells_) + 2;
  if (!static_.init(arena, n) || !static_.resize(n) || !obstacle_.init(arena, n) ||
      !obstacle_.resize(n) || !semantic_.init(arena, n) || !semantic_.resize(n) ||
      !base_.init(arena, n) || !base_.resize(n) || !cost_.init(arena, n) || !cost_.resize(n) ||
      !dist_.init(arena, n) || !dist_.resize(n) || !d2_.init(arena, n) || !d2_.resize(n) ||
      !line_d_.init(arena, line) || !line_d_.resize(line) || !line_f_.init(arena, line) ||
      !line_f_.resize(line) || !line_s_.init(arena, line + 1) || !line_s_.resize(line + 1) ||
      !line_v_.init(arena, line) || !line_v_.resize(line) || !col_.init(arena, line) ||
      !col_.resize(line) || !row_.init(arena, line) || !row_.resize(line) ||
      !cost_table_.init(arena, table) || !cost_table_.resize(table) ||
      !dist_table_.init(arena, table) || !dist_table_.resize(table) || !ray_stamp_.init(arena, n) ||
      !ray_stamp_.resize(n) || !mark_stamp_.init(arena, n) || !mark_stamp_.resize(n) ||
      !marks_.init(arena, n)) {
    return false;
  }
  std::fill(ray_stamp_.data(), ray_stamp_.data() + n, 0U);
  std::fill(mark_stamp_.data(), mark_stamp_.data() + n, 0U);
  const auto cap_m = static_cast<float>(p_.inflation.distance_cap);
  const auto res = static_cast<float>(p.resolution);
  for (std::size_t k = 0; k + 1 < table; ++k) {
    cost_table_[k] = cost_for_distance(std::sqrt(static_cast<double>(k)) * p.resolution);
    dist_table_[k] = std::min(cap_m, std::sqrt(static_cast<float>(k)) * res);
  }
  cost_table_[table - 1] = kCostFree;
  dist_table_[table - 1] = cap_m;
  std::fill(static_.data(), static_.data() + n, kCostUnknown);
  std::fill(obstacle_.data(), obstacle_.data() + n, kNoInfo);
  std::fill(semantic_.data(), semantic_.data() + n, kSemanticNone);
  ox_ = 0;
  oy_ = 0;
  if (p_.rolling) {
    ox_ = -p.nx / 2;
    oy_ = -p.ny / 2;
  }
  update_all();
  return true;
}

std::uint8_t Costmap::cost_for_distance(double d) const {
  const InflationParams& in = p_.inflation;
  if (d <= 0.0) return kCostLethal;
  if (d <= in.inscribed_radius) return kCostInscribed;
  if (d > in.inflation_radius) return kCostFree;
  const double c = kCostMaxInflated * std::exp(-in.cost_scaling_factor * (d - in.inscribed_radius));
  return static_cast<std::uint8_t>(std::clamp(c, 0.0, static_cast<double>(kCostMaxInflated)));
}

CellBox Costmap::clip(CellBox b) const {
  b.x0 = std::max(b.x0, ox_);
  b.y0 = std::max(b.y0, oy_);
  b.x1 = std::min(b.x1, ox_ + p_.nx);
  b.y1 = std::min(b.y1, oy_ + p_.ny);
  return b;
}

void Costmap::forget(int gx, int gy) {
  const std::size_t i = index(gx, gy);
  static_[i] = kCostUnknown;
  obstacle_[i] = kNoInfo;
  semantic_[i] = kSemanticNone;
}

void Costmap::move_to(double x, double y) {
  if (!p_.rolling) return;
  const int nox = cell_x(x) - p_.nx / 2;
  const int noy = cell_y(y) - p_.ny / 2;
  if (nox == ox_ && noy == oy_) return;
  const int dx = nox - ox_, dy = noy - oy_;
  ox_ = nox;
  oy_ = noy;
  if (std::abs(dx) >= p_.nx || std::abs(dy) >= p_.ny) {
    for (int gy = oy_; gy < oy_ + p_.ny; ++gy) {
      for (int gx = ox_; gx < ox_ + p_.nx; ++gx) forget(gx, gy);
    }
    dirty_ = window();
    return;
  }
  // The entering columns (all rows of the new window), then the entering rows (the columns
  // that stayed): each reuses the slot of a cell that left.
  const int cx0 = dx > 0 ? ox_ + p_.nx - dx : ox_;
  const int cx1 = dx > 0 ? ox_ + p_.nx : ox_ - dx;
  for (int gy = oy_; gy < oy_ + p_.ny; ++gy) {
    for (int gx = cx0; gx < cx1; ++gx) forget(gx, gy);
  }
  const int ry0 = dy > 0 ? oy_ + p_.ny - dy : oy_;
  const int ry1 = dy > 0 ? oy_ + p_.ny : oy_ - dy;
  const int sx0 = dx > 0 ? ox_ : cx1;
  const int sx1 = dx > 0 ? cx0 : ox_ + p_.nx;
  for (int gy = ry0; gy < ry1; ++gy) {
    for (int gx = sx0; gx < sx1; ++gx) forget(gx, gy);
  }
  if (cx1 > cx0) dirty_.add(CellBox{cx0, oy_, cx1, oy_ + p_.ny});
  if (ry1 > ry0) dirty_.add(CellBox{ox_, ry0, ox_ + p_.nx, ry1});
}

void Costmap::set_static(int gx, int gy, std::uint8_t v) {
  if (!contains(gx, gy)) return;
  std::uint8_t& c = static_[index(gx, gy)];
  if (c == v) return;
  c = v;
  touch(gx, gy);
}

void Costmap::set_semantic(int gx, int gy, std::uint8_t v) {
  if (!contains(gx, gy)) return;
  std::uint8_t& c = semantic_[index(gx, gy)];
  if (c == v) return;
  c = v;
  touch(gx, gy);
}

void Costmap::clear_semantic() {
  for (int gy = oy_; gy < oy_ + p_.ny; ++gy) {
    for (int gx = ox_; gx < ox_ + p_.nx; ++gx) set_semantic(gx, gy, kSemanticNone);
  }
}

void Costmap::mark(int gx, int gy) {
  if (!contains(gx, gy)) return;
  std::uint8_t& c = obstacle_[index(gx, gy)];
  if (c == kCostLethal) return;
  c = kCostLethal;
  touch(gx, gy);
}

void Costmap::clear_ray(int sx, int sy, int ex, int ey, bool include_end) {
  // Every cell from the sensor's on was seen through.
  clear_cells(sx, sy, ex, ey);
  if (include_end && contains(ex, ey)) clear_cell(index(ex, ey), ex, ey);
}

void Costmap::clear_cells(int sx, int sy, int ex, int ey) {
  if (!contains(sx, sy) || !contains(ex, ey)) {
    core::trace_grid_line(sx, sy, ex, ey, [&](int x, int y, bool end) {
      if (!end && contains(x, y)) clear_cell(index(x, y), x, y);
    });
    return;
  }
  // Both ends in the window, so is every cell between: step the storage column and row
  // (wrapping on a rolling map) instead of an index with two modulos per cell.
  const int dx = std::abs(ex - sx), dy = -std::abs(ey - sy);
  const int stx = sx < ex ? 1 : -1, sty = sy < ey ? 1 : -1;
  const int nx = p_.nx, ny = p_.ny;
  int err = dx + dy, x = sx, y = sy;
  const std::size_t i0 = index(sx, sy);
  int col = static_cast<int>(i0 % static_cast<std::size_t>(nx));
  int row = static_cast<int>(i0 / static_cast<std::size_t>(nx));
  while (x != ex || y != ey) {
    clear_cell(static_cast<std::size_t>(row) * static_cast<std::size_t>(nx) +
                   static_cast<std::size_t>(col),
               x, y);
    const int e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      x += stx;
      col += stx;
      if (col == nx) col = 0;
      if (col < 0) col = nx - 1;
    }
    if (e2 <= dx) {
      err += dx;
      y += sty;
      row += sty;
      if (row == ny) row = 0;
      if (row < 0) row = ny - 1;
    }
  }
}

void Costmap::begin_sweep() {
  end_sweep();          // marks of a sweep never ended land first
  if (++sweep_ == 0) {  // stamps wrapped: none may look current
    std::fill(mark_stamp_.data(), mark_stamp_.data() + mark_stamp_.size(), 0U);
    sweep_ = 1;
  }
}

void Costmap::sweep_ray(int sx, int sy, int ex, int ey, RayEnd end) {
  if (!batch_open_ || sx != batch_sx_ || sy != batch_sy_) {
    // A new origin cell: the rays traced so far are not this origin's.
    if (++batch_ >= (1U << 31)) {
      std::fill(ray_stamp_.data(), ray_stamp_.data() + ray_stamp_.size(), 0U);
      batch_ = 1;
    }
    batch_sx_ = sx;
    batch_sy_ = sy;
    batch_open_ = true;
  }
  if (contains(ex, ey)) {
    const std::size_t i = index(ex, ey);
    std::uint32_t& st = ray_stamp_[i];
    const bool traced = (st >> 1U) == batch_;
    if (!traced) {
      st = batch_ << 1U;
      clear_cells(sx, sy, ex, ey);
      ++rays_traced_;
    } else {
      ++rays_merged_;
    }
    if (end == RayEnd::kClear && (st & 1U) == 0) {
      st |= 1U;
      clear_cell(i, ex, ey);
    } else if (end == RayEnd::kMark && mark_stamp_[i] != sweep_) {
      mark_stamp_[i] = sweep_;
      (void)marks_.push_back({ex, ey});  // capacity: every cell
    }
    return;
  }
  clear_cells(sx, sy, ex, ey);  // an end outside the window: no cell to key it by
  ++rays_traced_;
}

void Costmap::end_sweep() {
  for (std::size_t k = 0; k < marks_.size(); ++k) mark(marks_[k].x, marks_[k].y);
  marks_.clear();
  batch_open_ = false;
}

void Costmap::clear_obstacles_around(double x, double y, double radius) {
  const int r = static_cast<int>(std::ceil(radius / p_.resolution));
  const int cx = cell_x(x), cy = cell_y(y);
  for (int gy = cy - r; gy <= cy + r; ++gy) {
    for (int gx = cx - r; gx <= cx + r; ++gx) {
      if (!contains(gx, gy) || (gx - cx) * (gx - cx) + (gy - cy) * (gy - cy) > r * r) continue;
      std::uint8_t& c = obstacle_[index(gx, gy)];
      if (c != kNoInfo) {
        c = kNoInfo;
        touch(gx, gy);
      }
    }
  }
}

void Costmap::combine(const CellBox& b) {
  const bool unknown_free = p_.unknown_is_free;
  // Over runs of cells that sit side by side in storage, so the loop has no index arithmetic
  // and vectorises.
  auto run = [&](std::size_t i0, int n) {
    const std::uint8_t* __restrict s = static_.data() + i0;
    const std::uint8_t* __restrict o = obstacle_.data() + i0;
    const std::uint8_t* __restrict m = semantic_.data() + i0;
    std::uint8_t* __restrict out = base_.data() + i0;
    // `|` and `&`, not `||` and `&&`: no branch per cell (half the cells of a cluttered map
    // go each way), so the loop vectorises.
    const bool may_be_unknown = !unknown_free;
    for (int k = 0; k < n; ++k) {
      const bool lethal = (m[k] == kSemanticLethal) | (o[k] == kCostLethal) | (s[k] == kCostLethal);
      const bool unknown = (s[k] == kCostUnknown) & (o[k] != kCostFree) &
                           (m[k] != kSemanticPassable) & may_be_unknown;
      out[k] = lethal ? kCostLethal : (unknown ? kCostUnknown : kCostFree);
    }
  };
  for (int gy = b.y0; gy < b.y1; ++gy) {
    for_row_runs(gy, b.x0, b.x1, [&](std::size_t i0, int, int n) { run(i0, n); });
  }
}

bool Costmap::edt_near(const std::int32_t* f, int n, std::int32_t* d) const {
  // On a cluttered row every cell has a source a cell or two away: the offsets 1, 2, ... in
  // turn, each a pass over the row (it vectorises), give the exact distances in a few passes.
  // Before pass k, d holds the minimum over offsets below k, so a cell with d <= k^2 is final
  // (any farther source adds at least k^2); a cell beyond the cap only needs passes up to it.
  // A row where a quarter of the cells has no source within the passes' reach (its f above
  // their last offset squared) seldom finishes in them: the envelope directly.
  std::int32_t most = 0;
  int near = 0;
  for (int x = 0; x < n; ++x) {
    d[x] = f[x];
    most = std::max(most, f[x]);
    near += f[x] <= kNearPasses * kNearPasses ? 1 : 0;
  }
  if (4 * near < 3 * n) return false;
  const std::int32_t cap = cap_cells_;
  for (std::int32_t k = 1; k <= cap && most > k * k; ++k) {
    if (k > kNearPasses) return false;  // sparse: the envelope costs less
    const std::int32_t k2 = k * k;
    const int m = std::min(k, n);
    for (int x = 0; x < m && x + k < n; ++x) d[x] = std::min(d[x], k2 + f[x + k]);
    for (int x = k; x + k < n; ++x) {
      const std::int32_t c = k2 + std::min(f[x - k], f[x + k]);
      d[x] = std::min(d[x], c);
    }
    for (int x = std::max(k, n - k); x < n; ++x) d[x] = std::min(d[x], k2 + f[x - k]);
    most = 0;
    for (int x = 0; x < n; ++x) most = std::max(most, d[x]);
  }
  return true;
}

// A row's squared distances: the near-source passes where the row is cluttered, else the
// Felzenszwalb-Huttenlocher lower envelope of parabolas, in integers: the squared distances
// are sums of squared integers, so each intersection test is a cross-multiplication instead
// of a division, and exact. f holds kFarSq where there is no source (such points add no
// parabola); d gets the squared distance, at most kFarSq.
void Costmap::edt_1d(const std::int32_t* f, int n, std::int32_t* d) {
  if (edt_near(f, n, d)) {
    ++rows_near_;
    return;
  }
  ++rows_envelope_;
  int* v = line_v_.data();
  std::int64_t* fv = line_f_.data();  // the envelope's f[v] + v^2
  int k = -1;
  for (int q = 0; q < n; ++q) {
    if (f[q] >= kFarSq) continue;
    const std::int64_t fq = f[q] + static_cast<std::int64_t>(q) * q;
    // Pop v[k] while the new parabola meets it at or left of where v[k] meets v[k - 1]
    // ((fq - fv[k]) / (q - v[k]) <= (fv[k] - fv[k - 1]) / (v[k] - v[k - 1]), both
    // denominators positive); the first one stays: its interval starts at minus infinity.
    while (k >= 1 && (fq - fv[k]) * (v[k] - v[k - 1]) <= (fv[k] - fv[k - 1]) * (q - v[k])) --k;
    ++k;
    v[k] = q;
    fv[k] = fq;
  }
  if (k < 0) {
    std::fill(d, d + n, kFarSq);
    return;
  }
  // Parabola e is no higher than e - 1 from the first q with fv[e] - fv[e - 1] <=
  // 2 q (v[e] - v[e - 1]) on (two parabolas of the same shape differ by a linear function):
  // that q once per parabola, by an exact integer ceiling, instead of a test per cell.
  std::int64_t* start = line_s_.data();
  for (int e = 1; e <= k; ++e) {
    const std::int64_t num = fv[e] - fv[e - 1];
    const auto den = 2 * static_cast<std::int64_t>(v[e] - v[e - 1]);
    start[e] = num >= 0 ? (num + den - 1) / den : -(-num / den);
  }
  start[k + 1] = std::numeric_limits<std::int64_t>::max();
  int j = 0;
  for (int q = 0; q < n; ++q) {
    while (q >= start[j + 1]) ++j;
    const std::int64_t dq = q - v[j];
    d[q] = static_cast<std::int32_t>(std::min<std::int64_t>(dq * dq + f[v[j]], kFarSq));
  }
}

void Costmap::inflate(const CellBox& write, const CellBox& src) {
  const int w = src.x1 - src.x0, h = src.y1 - src.y0;
  std::int32_t* d = line_d_.data();
  // Storage offsets of the region's columns and rows, once (the rolling map's modulo).
  std::size_t* col = col_.data();
  std::size_t* row = row_.data();
  for (int x = 0; x < w; ++x) col[x] = index(src.x0 + x, src.y0);
  for (int y = 0; y < h; ++y) row[y] = index(src.x0, src.y0 + y) - index(src.x0, src.y0);
  const std::uint8_t* base = base_.data();
  // Columns: the distance along y to the nearest lethal cell of the column. The sources are
  // binary, so two sweeps over whole rows give it exactly (top down, then bottom up; the
  // first phase of Meijster's transform): each reads and writes rows, where walking a
  // column of a wide map touches one cache line per cell. Beyond the cap no distance
  // through that cell can be within the cap: it is no source for the rows (kFarSq).
  const auto wz = static_cast<std::size_t>(w);
  std::int32_t* g = d2_.data();
  constexpr std::int32_t kNone = 1 << 28;  // no lethal cell above (or below); no overflow
  // The region's columns sit side by side in storage unless a rolling map wraps inside it.
  const bool contiguous = col[w - 1] == col[0] + static_cast<std::size_t>(w - 1);
  // No branch per cell (it mispredicts on a cluttered map), so the loops vectorise: the
  // first row apart, no load under a condition.
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* b = base + row[y];
    std::int32_t* __restrict gr = g + static_cast<std::size_t>(y) * wz;
    const std::int32_t* __restrict gp = y > 0 ? gr - wz : nullptr;
    if (contiguous && gp != nullptr) {
      const std::uint8_t* __restrict bc = b + col[0];
      for (int x = 0; x < w; ++x) gr[x] = bc[x] == kCostLethal ? 0 : gp[x] + 1;
    } else if (contiguous) {
      const std::uint8_t* __restrict bc = b + col[0];
      for (int x = 0; x < w; ++x) gr[x] = bc[x] == kCostLethal ? 0 : kNone;
    } else if (gp != nullptr) {
      for (int x = 0; x < w; ++x) gr[x] = b[col[x]] == kCostLethal ? 0 : gp[x] + 1;
    } else {
      for (int x = 0; x < w; ++x) gr[x] = b[col[x]] == kCostLethal ? 0 : kNone;
    }
  }
  // Bottom up, squared as each row is final (the row above reads the unsquared distances,
  // kept in the line buffer the rows' pass uses later).
  const std::int32_t cap = cap_cells_;
  std::int32_t* __restrict below = d;
  std::fill(below, below + w, kNone);
  for (int y = h - 1; y >= 0; --y) {
    std::int32_t* __restrict gr = g + static_cast<std::size_t>(y) * wz;
    for (int x = 0; x < w; ++x) {
      const std::int32_t v = std::min(gr[x], below[x] + 1);
      const std::int32_t c = std::min(v, cap);
      below[x] = v;
      gr[x] = v > cap ? kFarSq : c * c;
    }
  }
  // Rows, over the rows of the written region only. A squared distance is a table index
  // up to the cap's, the entry past it beyond; a lethal cell is its own source (0: lethal,
  // 0 m).
  const auto beyond = static_cast<std::int32_t>(cost_table_.size() - 1);
  const std::uint8_t* costs = cost_table_.data();
  const float* dists = dist_table_.data();
  for (int gy = write.y0; gy < write.y1; ++gy) {
    edt_1d(&d2_[static_cast<std::size_t>(gy - src.y0) * wz], w, d);
    const std::size_t r = row[gy - src.y0];
    const auto cell = [&](std::size_t i, std::int32_t q) {
      const auto k = static_cast<std::size_t>(std::min(q, beyond));
      const std::uint8_t c = costs[k];
      const std::uint8_t unknown = c >= kCostInscribed ? kCostInscribed : kCostUnknown;
      dist_[i] = dists[k];
      cost_[i] = base_[i] == kCostUnknown ? unknown : c;
    };
    if (contiguous) {
      const std::size_t i0 = col[0] + r - static_cast<std::size_t>(src.x0);
      for (int gx = write.x0; gx < write.x1; ++gx) {
        cell(i0 + static_cast<std::size_t>(gx), d[gx - src.x0]);
      }
    } else {
      for (int gx = write.x0; gx < write.x1; ++gx) {
        cell(col[gx - src.x0] + r, d[gx - src.x0]);
      }
    }
  }
  cells_inflated_ += static_cast<std::uint64_t>(write.x1 - write.x0) *
                     static_cast<std::uint64_t>(write.y1 - write.y0);
}

CellBox Costmap::update() {
  const CellBox changed = clip(dirty_);
  dirty_ = {};
  if (changed.empty()) return {};
  combine(changed);
  const CellBox write = clip({changed.x0 - cap_cells_, changed.y0 - cap_cells_,
                              changed.x1 + cap_cells_, changed.y1 + cap_cells_});
  const CellBox src = clip(
      {write.x0 - cap_cells_, write.y0 - cap_cells_, write.x1 + cap_cells_, write.y1 + cap_cells_});
  inflate(write, src);
  ++updates_;
  return write;
}

CellBox Costmap::update_all() {
  dirty_ = window();
  return update();
}

}  // namespace strider::nav
