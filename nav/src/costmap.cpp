#include "strider/nav/costmap.hpp"

#include <algorithm>
#include <cstdlib>

#include "strider/core/grid_line.hpp"

namespace strider::nav {

namespace {
constexpr std::uint8_t kNoInfo = kCostUnknown;  // obstacle layer: never seen
constexpr float kFar = 1e20F;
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
      !line_d_.init(arena, line) || !line_d_.resize(line) || !line_z_.init(arena, line + 1) ||
      !line_z_.resize(line + 1) || !line_v_.init(arena, line) || !line_v_.resize(line) ||
      !col_.init(arena, line) || !col_.resize(line) || !row_.init(arena, line) ||
      !row_.resize(line) || !cost_table_.init(arena, table) || !cost_table_.resize(table) ||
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
    for (int k = 0; k < n; ++k) {
      const bool lethal = m[k] == kSemanticLethal || o[k] == kCostLethal || s[k] == kCostLethal;
      const bool unknown =
          s[k] == kCostUnknown && o[k] != kCostFree && m[k] != kSemanticPassable && !unknown_free;
      out[k] = lethal ? kCostLethal : (unknown ? kCostUnknown : kCostFree);
    }
  };
  for (int gy = b.y0; gy < b.y1; ++gy) {
    for_row_runs(gy, b.x0, b.x1, [&](std::size_t i0, int, int n) { run(i0, n); });
  }
}

// Felzenszwalb-Huttenlocher lower envelope of parabolas; f holds kFar where there is no
// source (such points add no parabola). d gets the squared distance, kFar when none.
void Costmap::edt_1d(const float* f, int n, float* d) {
  int* v = line_v_.data();
  float* z = line_z_.data();
  int k = -1;
  for (int q = 0; q < n; ++q) {
    if (f[q] >= kFar) continue;
    const auto fq = f[q] + static_cast<float>(q) * static_cast<float>(q);
    float s = 0.0F;
    while (k >= 0) {
      const int p = v[k];
      s = (fq - (f[p] + static_cast<float>(p) * static_cast<float>(p))) /
          (2.0F * static_cast<float>(q - p));
      if (s > z[k]) break;
      --k;
    }
    ++k;
    v[k] = q;
    z[k] = k == 0 ? -kFar : s;
    z[k + 1] = kFar;
  }
  if (k < 0) {
    std::fill(d, d + n, kFar);
    return;
  }
  int j = 0;
  for (int q = 0; q < n; ++q) {
    while (z[j + 1] < static_cast<float>(q)) ++j;
    const auto dq = static_cast<float>(q - v[j]);
    d[q] = dq * dq + f[v[j]];
  }
}

void Costmap::inflate(const CellBox& write, const CellBox& src) {
  const int w = src.x1 - src.x0, h = src.y1 - src.y0;
  float* d = line_d_.data();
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
  // through that cell can be within the cap: it is no source for the rows (kFar).
  const auto wz = static_cast<std::size_t>(w);
  float* g = d2_.data();
  constexpr float kNone = 1e9F;
  // The region's columns sit side by side in storage unless a rolling map wraps inside it.
  const bool contiguous = col[w - 1] == col[0] + static_cast<std::size_t>(w - 1);
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* b = base + row[y];
    float* __restrict gr = g + static_cast<std::size_t>(y) * wz;
    const float* __restrict gp = y > 0 ? gr - wz : nullptr;
    if (contiguous) {
      const std::uint8_t* __restrict bc = b + col[0];
      for (int x = 0; x < w; ++x) {
        gr[x] = bc[x] == kCostLethal ? 0.0F : (gp != nullptr ? gp[x] + 1.0F : kNone);
      }
    } else {
      for (int x = 0; x < w; ++x) {
        gr[x] = b[col[x]] == kCostLethal ? 0.0F : (gp != nullptr ? gp[x] + 1.0F : kNone);
      }
    }
  }
  const auto cap_f = static_cast<float>(cap_cells_);
  for (int y = h - 1; y >= 0; --y) {
    float* __restrict gr = g + static_cast<std::size_t>(y) * wz;
    const float* __restrict gn = y + 1 < h ? gr + wz : nullptr;
    for (int x = 0; x < w; ++x) {
      const float v = gn != nullptr ? std::min(gr[x], gn[x] + 1.0F) : gr[x];
      gr[x] = v;
    }
  }
  // Squared, in place.
  for (std::size_t i = 0; i < wz * static_cast<std::size_t>(h); ++i) {
    g[i] = g[i] > cap_f ? kFar : g[i] * g[i];
  }
  // Rows, over the rows of the written region only.
  const float cap2 = static_cast<float>(cap_cells_) * static_cast<float>(cap_cells_);
  const std::size_t beyond = cost_table_.size() - 1;  // the tables' entry past the cap
  for (int gy = write.y0; gy < write.y1; ++gy) {
    const float* line = &d2_[static_cast<std::size_t>(gy - src.y0) * w];
    edt_1d(line, w, d);
    const std::size_t r = row[gy - src.y0];
    for (int gx = write.x0; gx < write.x1; ++gx) {
      // Squared distances are sums of squared integers, exact in float: a table index. A
      // lethal cell is its own source (0: lethal, 0 m).
      const float q = d[gx - src.x0];
      const std::size_t k = q <= cap2 ? static_cast<std::size_t>(q) : beyond;
      const std::size_t i = col[gx - src.x0] + r;
      std::uint8_t c = cost_table_[k];
      dist_[i] = dist_table_[k];
      if (base_[i] == kCostUnknown) c = c >= kCostInscribed ? kCostInscribed : kCostUnknown;
      cost_[i] = c;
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
