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
  const auto table =
      static_cast<std::size_t>(cap_cells_) * static_cast<std::size_t>(cap_cells_) + 1;
  if (!static_.init(arena, n) || !static_.resize(n) || !obstacle_.init(arena, n) ||
      !obstacle_.resize(n) || !semantic_.init(arena, n) || !semantic_.resize(n) ||
      !base_.init(arena, n) || !base_.resize(n) || !cost_.init(arena, n) || !cost_.resize(n) ||
      !dist_.init(arena, n) || !dist_.resize(n) || !d2_.init(arena, n) || !d2_.resize(n) ||
      !line_f_.init(arena, line) || !line_f_.resize(line) || !line_d_.init(arena, line) ||
      !line_d_.resize(line) || !line_z_.init(arena, line + 1) || !line_z_.resize(line + 1) ||
      !line_v_.init(arena, line) || !line_v_.resize(line) || !col_.init(arena, line) ||
      !col_.resize(line) || !row_.init(arena, line) || !row_.resize(line) ||
      !cost_table_.init(arena, table) || !cost_table_.resize(table)) {
    return false;
  }
  for (std::size_t k = 0; k < table; ++k) {
    cost_table_[k] = cost_for_distance(std::sqrt(static_cast<double>(k)) * p.resolution);
  }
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
  core::trace_grid_line(sx, sy, ex, ey, [&](int x, int y, bool end) {
    if ((end && !include_end) || !contains(x, y)) return;
    std::uint8_t& c = obstacle_[index(x, y)];
    if (c != kCostFree) {
      c = kCostFree;
      touch(x, y);
    }
  });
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
  for (int gy = b.y0; gy < b.y1; ++gy) {
    for (int gx = b.x0; gx < b.x1; ++gx) {
      const std::size_t i = index(gx, gy);
      const std::uint8_t s = static_[i], o = obstacle_[i], m = semantic_[i];
      std::uint8_t v = kCostFree;
      if (m == kSemanticLethal || o == kCostLethal || s == kCostLethal) {
        v = kCostLethal;
      } else if (s == kCostUnknown && o != kCostFree && m != kSemanticPassable &&
                 !p_.unknown_is_free) {
        v = kCostUnknown;
      }
      base_[i] = v;
    }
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
  float* f = line_f_.data();
  float* d = line_d_.data();
  // Storage offsets of the region's columns and rows, once (the rolling map's modulo).
  std::size_t* col = col_.data();
  std::size_t* row = row_.data();
  for (int x = 0; x < w; ++x) col[x] = index(src.x0 + x, src.y0);
  for (int y = 0; y < h; ++y) row[y] = index(src.x0, src.y0 + y) - index(src.x0, src.y0);
  const std::uint8_t* base = base_.data();
  // Columns: distance along y to the nearest source in the column.
  for (int x = 0; x < w; ++x) {
    const std::uint8_t* bc = base + col[x];
    for (int y = 0; y < h; ++y) f[y] = bc[row[y]] == kCostLethal ? 0.0F : kFar;
    edt_1d(f, h, d);
    for (int y = 0; y < h; ++y) d2_[static_cast<std::size_t>(y) * w + x] = d[y];
  }
  // Rows, over the rows of the written region only.
  const float cap2 = static_cast<float>(cap_cells_) * static_cast<float>(cap_cells_);
  const auto cap_m = static_cast<float>(p_.inflation.distance_cap);
  const auto res = static_cast<float>(p_.resolution);
  for (int gy = write.y0; gy < write.y1; ++gy) {
    const float* line = &d2_[static_cast<std::size_t>(gy - src.y0) * w];
    std::copy(line, line + w, f);
    edt_1d(f, w, d);
    const std::size_t r = row[gy - src.y0];
    for (int gx = write.x0; gx < write.x1; ++gx) {
      const float q = d[gx - src.x0];
      const std::size_t i = col[gx - src.x0] + r;
      const std::uint8_t b = base_[i];
      if (b == kCostLethal) {
        cost_[i] = kCostLethal;
        dist_[i] = 0.0F;
        continue;
      }
      std::uint8_t c = kCostFree;
      if (q <= cap2) {
        c = cost_table_[static_cast<std::size_t>(q)];
        dist_[i] = std::min(cap_m, std::sqrt(q) * res);
      } else {
        dist_[i] = cap_m;
      }
      if (b == kCostUnknown) c = c >= kCostInscribed ? kCostInscribed : kCostUnknown;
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
