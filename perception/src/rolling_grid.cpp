#include "strider/perception/rolling_grid.hpp"

#include <algorithm>
#include <cstring>
#include <new>

namespace strider::perception {

namespace {
constexpr std::int64_t kU = RollingGrid::kUnitsPerVoxel;
// floor and round without a libm call (baseline x86-64 has no rounding instruction); valid for
// the grid's coordinate range, far inside int64.
inline std::int64_t ifloor(double v) {
  const auto i = static_cast<std::int64_t>(v);
  return i - (v < static_cast<double>(i) ? 1 : 0);
}
inline std::int32_t iround(double v) {
  return static_cast<std::int32_t>(ifloor(v + 0.5));
}
}  // namespace

bool RollingGrid::init(core::Arena& arena, const GridExtent& g, std::uint32_t max_nodes,
                       double alpha, const PlaneParams& planes) {
  for (int a = 0; a < 3; ++a) n_[a] = static_cast<int>(g.cells(a));
  if (n_[0] < 2 || n_[1] < 2 || n_[2] < 1 || n_[2] > 64 || max_nodes == 0) return false;
  voxel_ = g.voxel;
  inv_voxel_ = 1.0 / voxel_;
  units_per_m_ = static_cast<double>(kU) / voxel_;
  z_min_ = g.min[2];
  planes_ = planes;
  own_planes_ = planes;
  own_planes_.max_curvature = planes.voxel_max_curvature;
  own_planes_.min_spread = planes.voxel_min_spread;
  for (int a = 0; a < 2; ++a) {
    max_shift_[a] = std::max(1, static_cast<int>(std::floor((1.0 - alpha) * n_[a] + 1e-9)));
  }
  k_max_ = 0;
  for (int r = 0; r < kRadii; ++r) {
    k_[r] = std::max(1, static_cast<int>(std::llround(planes.radii[r] / voxel_ - 0.5)));
    k_max_ = std::max(k_max_, k_[r]);
  }
  cells_ = static_cast<std::uint32_t>(n_[0]) * static_cast<std::uint32_t>(n_[1]) *
           static_cast<std::uint32_t>(n_[2]);
  heads_ = arena.allocate<std::uint32_t>(cells_);
  mask_ = arena.allocate<std::uint8_t>(cells_);
  scratch_ = arena.allocate<std::uint8_t>(cells_);
  colmask_ = arena.allocate<std::uint64_t>(cells_ / static_cast<std::uint32_t>(n_[2]));
  nodes_ = arena.allocate<Node>(max_nodes);
  free_ = arena.allocate<std::uint32_t>(max_nodes);
  for (int a = 0; a < 3; ++a) slice_head_[a] = arena.allocate<std::uint32_t>(n_[a]);
  if (heads_ == nullptr || mask_ == nullptr || scratch_ == nullptr || colmask_ == nullptr ||
      nodes_ == nullptr || free_ == nullptr || slice_head_[0] == nullptr ||
      slice_head_[1] == nullptr || slice_head_[2] == nullptr) {
    return false;
  }
  for (std::uint32_t i = 0; i < max_nodes; ++i) new (&nodes_[i]) Node();
  max_nodes_ = max_nodes;
  clear_all();
  active_ = false;
  return true;
}

std::size_t RollingGrid::bytes() const {
  return static_cast<std::size_t>(cells_) * (sizeof(std::uint32_t) + 2) +
         static_cast<std::size_t>(cells_ / static_cast<std::uint32_t>(n_[2])) *
             sizeof(std::uint64_t) +
         static_cast<std::size_t>(max_nodes_) * (sizeof(Node) + sizeof(std::uint32_t)) +
         static_cast<std::size_t>(n_[0] + n_[1] + n_[2]) * sizeof(std::uint32_t);
}

void RollingGrid::clear_all() {
  for (std::uint32_t c = 0; c < cells_; ++c) heads_[c] = kNone;
  std::memset(colmask_, 0, sizeof(std::uint64_t) * cells_ / static_cast<std::uint32_t>(n_[2]));
  std::memset(mask_, 0, cells_);
  for (int a = 0; a < 3; ++a) {
    for (int i = 0; i < n_[a]; ++i) slice_head_[a][i] = kNone;
  }
  for (std::uint32_t i = 0; i < max_nodes_; ++i) {
    nodes_[i].cell = kNone;
    free_[i] = max_nodes_ - 1 - i;
  }
  free_top_ = max_nodes_;
  used_ = 0;
}

Box3 RollingGrid::box(int lx0, int lx1, int ly0, int ly1) const {
  Box3 b;
  b.min[0] = static_cast<double>(g0_[0] + lx0) * voxel_;
  b.max[0] = static_cast<double>(g0_[0] + lx1) * voxel_;
  b.min[1] = static_cast<double>(g0_[1] + ly0) * voxel_;
  b.max[1] = static_cast<double>(g0_[1] + ly1) * voxel_;
  b.min[2] = z_min_;
  b.max[2] = z_min_ + n_[2] * voxel_;
  return b;
}

bool RollingGrid::locate(double x, double y, double z, Loc& loc) const {
  const std::int64_t ix = ifloor(x * inv_voxel_);
  const std::int64_t iy = ifloor(y * inv_voxel_);
  const std::int64_t iz = ifloor((z - z_min_) * inv_voxel_);
  const std::int64_t lx = ix - g0_[0];
  const std::int64_t ly = iy - g0_[1];
  if (lx < 0 || lx >= n_[0] || ly < 0 || ly >= n_[1] || iz < 0 || iz >= n_[2]) return false;
  loc.l[0] = static_cast<int>(lx);
  loc.l[1] = static_cast<int>(ly);
  loc.l[2] = static_cast<int>(iz);
  const double half = 0.5 * voxel_;
  loc.o[0] = iround((x - (static_cast<double>(ix) * voxel_ + half)) * units_per_m_);
  loc.o[1] = iround((y - (static_cast<double>(iy) * voxel_ + half)) * units_per_m_);
  loc.o[2] = iround((z - z_min_ - (static_cast<double>(iz) * voxel_ + half)) * units_per_m_);
  return true;
}

bool RollingGrid::update(double x, double y, double z, std::uint32_t scx, std::uint32_t scy,
                         int sign) {
  if (!active_ || degraded_) return false;  // callers test may_contain() first
  Loc loc;
  if (!locate(x, y, z, loc)) return false;
  if (pending_) {
    // A point of R_new whose static column the refill has not reached yet is left to it.
    const int b = band_of(loc.l[0], loc.l[1]);
    if (b >= 0 && (scx > col_next_[b] || (scx == col_next_[b] && scy >= row_next_[b]))) {
      return false;
    }
  }
  return apply(loc, sign);
}

bool RollingGrid::apply(const Loc& loc, int sign) {
  const std::uint32_t cell = phys_cell(loc.l[0], loc.l[1], loc.l[2]);
  std::uint32_t n = heads_[cell];
  if (n == kNone) {
    if (sign < 0) {
      ++counters_.remove_misses;
      return false;
    }
    if (free_top_ == 0) {
      ++counters_.inventory_exhausted;
      degraded_ = true;
      return false;
    }
    n = free_[--free_top_];
    Node& node = nodes_[n];
    node.m = VoxelMoments{};
    for (PlaneFit& f : node.fit) f = PlaneFit{};
    node.cell = cell;
    const std::uint32_t slice[3] = {static_cast<std::uint32_t>(phys(0, loc.l[0])),
                                    static_cast<std::uint32_t>(phys(1, loc.l[1])),
                                    static_cast<std::uint32_t>(loc.l[2])};
    for (int a = 0; a < 3; ++a) {
      const std::uint32_t h = slice_head_[a][slice[a]];
      node.prev[a] = kNone;
      node.next[a] = h;
      if (h != kNone) nodes_[h].prev[a] = n;
      slice_head_[a][slice[a]] = n;
    }
    heads_[cell] = n;
    colmask_[cell / static_cast<std::uint32_t>(n_[2])] |= std::uint64_t{1} << loc.l[2];
    if (++used_ > peak_) peak_ = used_;
  }
  VoxelMoments& m = nodes_[n].m;
  const std::int64_t o[3] = {loc.o[0], loc.o[1], loc.o[2]};
  m.s1[0] += sign * o[0];
  m.s1[1] += sign * o[1];
  m.s1[2] += sign * o[2];
  m.s2[0] += sign * o[0] * o[0];
  m.s2[1] += sign * o[0] * o[1];
  m.s2[2] += sign * o[0] * o[2];
  m.s2[3] += sign * o[1] * o[1];
  m.s2[4] += sign * o[1] * o[2];
  m.s2[5] += sign * o[2] * o[2];
  mask_[cell] |= 1;
  if (sign > 0) {
    ++m.count;
  } else if (--m.count == 0) {
    release(n);
  }
  return true;
}

void RollingGrid::unlink(int axis, std::uint32_t n, std::uint32_t slice) {
  Node& node = nodes_[n];
  if (node.prev[axis] != kNone) {
    nodes_[node.prev[axis]].next[axis] = node.next[axis];
  } else {
    slice_head_[axis][slice] = node.next[axis];
  }
  if (node.next[axis] != kNone) nodes_[node.next[axis]].prev[axis] = node.prev[axis];
}

void RollingGrid::slices_of(std::uint32_t cell, std::uint32_t s[3]) const {
  const auto nz = static_cast<std::uint32_t>(n_[2]);
  const auto nx = static_cast<std::uint32_t>(n_[0]);
  s[2] = cell % nz;
  s[0] = (cell / nz) % nx;
  s[1] = cell / (nz * nx);
}

void RollingGrid::release(std::uint32_t n) {
  Node& node = nodes_[n];
  std::uint32_t s[3];
  slices_of(node.cell, s);
  for (int a = 0; a < 3; ++a) unlink(a, n, s[a]);
  heads_[node.cell] = kNone;
  const auto nz = static_cast<std::uint32_t>(n_[2]);
  colmask_[node.cell / nz] &= ~(std::uint64_t{1} << (node.cell % nz));
  node.cell = kNone;
  free_[free_top_++] = n;
  --used_;
}

void RollingGrid::free_slice(int axis, int p) {
  std::uint32_t n = slice_head_[axis][p];
  while (n != kNone) {
    const std::uint32_t next = nodes_[n].next[axis];
    release(n);
    n = next;
  }
  // Cells of the slice that left are the cells that enter: their change bits start clean.
  const int nx = n_[0], ny = n_[1], nz = n_[2];
  if (axis == 0) {
    for (int py = 0; py < ny; ++py) {
      std::memset(mask_ + (static_cast<std::size_t>(py) * nx + p) * nz, 0,
                  static_cast<std::size_t>(nz));
    }
  } else {
    std::memset(mask_ + static_cast<std::size_t>(p) * nx * nz, 0,
                static_cast<std::size_t>(nx) * nz);
  }
  ++counters_.slices_invalidated;
}

void RollingGrid::set_bounds() {
  // One voxel of margin: the exact test is the floor in locate().
  lo_[0] = (static_cast<double>(g0_[0]) - 1) * voxel_;
  hi_[0] = (static_cast<double>(g0_[0] + n_[0]) + 1) * voxel_;
  lo_[1] = (static_cast<double>(g0_[1]) - 1) * voxel_;
  hi_[1] = (static_cast<double>(g0_[1] + n_[1]) + 1) * voxel_;
  lo_[2] = z_min_ - voxel_;
  hi_[2] = z_min_ + (n_[2] + 1) * voxel_;
}

void RollingGrid::roll(int axis, int d) {
  const int n = n_[axis];
  if (d > 0) {
    for (int l = 0; l < d; ++l) free_slice(axis, phys(axis, l));
    origin_[axis] = (origin_[axis] + d) % n;
  } else {
    for (int l = n + d; l < n; ++l) free_slice(axis, phys(axis, l));
    origin_[axis] = (origin_[axis] + d + n) % n;
  }
  g0_[axis] += d;
  set_bounds();
  int& lo = axis == 0 ? new_x0_ : new_y0_;
  int& hi = axis == 0 ? new_x1_ : new_y1_;
  lo = d > 0 ? n - d : 0;
  hi = d > 0 ? n : -d;
  // Voxels now at the trailing edge lost neighbours: they refit themselves.
  const int b0 = d > 0 ? 0 : n - std::min(k_max_, n);
  const int b1 = d > 0 ? std::min(k_max_, n) : n;
  for (int l = b0; l < b1; ++l) {
    for (int o = 0; o < n_[1 - axis]; ++o) {
      for (int lz = 0; lz < n_[2]; ++lz) {
        mask_[axis == 0 ? phys_cell(l, o, lz) : phys_cell(o, l, lz)] |= 2;
      }
    }
  }
  ++(axis == 0 ? counters_.rolls_x : counters_.rolls_y);
}

void RollingGrid::set_pending(const StaticGrid& sg) {
  pending_ = false;
  const Box3 boxes[2] = {box(new_x0_, new_x1_, 0, n_[1]), box(0, n_[0], new_y0_, new_y1_)};
  const bool used[2] = {new_x1_ > new_x0_, new_y1_ > new_y0_};
  for (int b = 0; b < 2; ++b) {
    std::uint32_t lo[3], hi[3];
    band_used_[b] = used[b] && sg.cell_range(boxes[b], lo, hi);
    col_hi_[b] = band_used_[b] ? hi[0] : 0;
    row_lo_[b] = band_used_[b] ? lo[1] : 0;
    row_hi_[b] = band_used_[b] ? hi[1] : 0;
    // Nothing done yet: every point of the band is at or after the first column.
    col_next_[b] = band_used_[b] ? lo[0] : 0xFFFFFFFFU;
    row_next_[b] = row_lo_[b];
    pending_ = pending_ || band_used_[b];
  }
  if (!pending_) new_x0_ = new_x1_ = new_y0_ = new_y1_ = 0;
}

void RollingGrid::begin_rebuild(std::int64_t gx0, std::int64_t gy0, const StaticGrid& sg) {
  clear_all();
  g0_[0] = gx0;
  g0_[1] = gy0;
  origin_[0] = origin_[1] = 0;
  set_bounds();
  active_ = true;
  degraded_ = false;
  fitting_ = false;
  new_x0_ = 0;
  new_x1_ = n_[0];
  new_y0_ = new_y1_ = 0;
  set_pending(sg);
}

std::uint32_t RollingGrid::begin_move(double cx, double cy, const StaticGrid& sg) {
  const std::int64_t tx = std::llround(cx * inv_voxel_ - 0.5 * n_[0]);
  const std::int64_t ty = std::llround(cy * inv_voxel_ - 0.5 * n_[1]);
  std::int64_t d[2] = {tx - g0_[0], ty - g0_[1]};
  if (!active_ || degraded_ || std::llabs(d[0]) >= n_[0] || std::llabs(d[1]) >= n_[1]) {
    if (active_) ++counters_.resets;
    begin_rebuild(tx, ty, sg);
    return cells_;
  }
  bool clamped = false;
  for (int a = 0; a < 2; ++a) {
    if (d[a] > max_shift_[a]) d[a] = max_shift_[a], clamped = true;
    if (d[a] < -max_shift_[a]) d[a] = -max_shift_[a], clamped = true;
  }
  if (clamped) ++counters_.clamped_moves;
  new_x0_ = new_x1_ = new_y0_ = new_y1_ = 0;
  if (d[0] != 0) roll(0, static_cast<int>(d[0]));
  if (d[1] != 0) roll(1, static_cast<int>(d[1]));
  set_pending(sg);
  const auto dx = static_cast<std::uint32_t>(std::llabs(d[0]));
  const auto dy = static_cast<std::uint32_t>(std::llabs(d[1]));
  return (dx * static_cast<std::uint32_t>(n_[1]) + dy * static_cast<std::uint32_t>(n_[0]) -
          dx * dy) *
         static_cast<std::uint32_t>(n_[2]);
}

bool RollingGrid::refill_step(const StaticGrid& sg, const PointRing& ring,
                              std::uint64_t max_visits) {
  if (!pending_) return true;
  const PointCodec& codec = sg.codec();
  const std::uint32_t* links = ring.links();
  std::uint64_t visits = 0;
  for (int b = 0; b < 2; ++b) {
    if (!band_used_[b]) continue;
    const Box3 bx = b == 0 ? box(new_x0_, new_x1_, 0, n_[1]) : box(0, n_[0], new_y0_, new_y1_);
    // One static-grid column (cx, cy; every z) at a time, x-major.
    while (col_next_[b] <= col_hi_[b]) {
      if (visits >= max_visits) {
        counters_.refill_visited += visits;
        return false;
      }
      const double v = codec.voxel();
      Box3 cell = bx;
      const double x0 = codec.origin(0) + col_next_[b] * v;
      const double y0 = codec.origin(1) + row_next_[b] * v;
      cell.min[0] = std::max(bx.min[0], x0);
      cell.max[0] = std::min(bx.max[0], x0 + v * 0.999999);
      cell.min[1] = std::max(bx.min[1], y0);
      cell.max[1] = std::min(bx.max[1], y0 + v * 0.999999);
      sg.for_each_in_box(cell, links, [&](std::uint32_t s) {
        ++visits;
        const std::uint64_t p = ring.packed(s);
        Loc loc;
        if (!locate(codec.x(p), codec.y(p), codec.z(p), loc)) return;
        if (band_of(loc.l[0], loc.l[1]) != b) return;
        if (apply(loc, +1)) ++counters_.refill_added;
      });
      if (++row_next_[b] > row_hi_[b]) {
        row_next_[b] = row_lo_[b];
        ++col_next_[b];
      }
    }
  }
  counters_.refill_visited += visits;
  pending_ = false;
  new_x0_ = new_x1_ = new_y0_ = new_y1_ = 0;
  return true;
}

std::uint32_t RollingGrid::rebuild(std::int64_t gx0, std::int64_t gy0, const StaticGrid& sg,
                                   const PointRing& ring) {
  begin_rebuild(gx0, gy0, sg);
  refill_step(sg, ring, ~std::uint64_t{0});
  return cells_;
}

std::uint32_t RollingGrid::move_to(double cx, double cy, const StaticGrid& sg,
                                   const PointRing& ring) {
  const std::uint32_t entered = begin_move(cx, cy, sg);
  refill_step(sg, ring, ~std::uint64_t{0});
  return entered;
}

void RollingGrid::dilate_seeds() {
  const int nx = n_[0], ny = n_[1], nz = n_[2];
  const int k = k_max_;
  auto cell = [&](int lx, int ly, int lz) { return phys_cell(lx, ly, lz); };
  // One sliding-window pass along a line of n cells: out(l) = any in(j) for |j - l| <= k.
  auto pass = [k](int n, auto&& in, auto&& out) {
    int cnt = 0;
    for (int j = 0; j <= std::min(k, n - 1); ++j) cnt += in(j) ? 1 : 0;
    for (int l = 0; l < n; ++l) {
      out(l, cnt > 0);
      if (l + k + 1 < n) cnt += in(l + k + 1) ? 1 : 0;
      if (l - k >= 0) cnt -= in(l - k) ? 1 : 0;
    }
  };
  // x: mask bit 0 -> scratch; y: scratch -> mask bit 3; z: mask bit 3 -> mask bit 2.
  for (int ly = 0; ly < ny; ++ly) {
    for (int lz = 0; lz < nz; ++lz) {
      pass(
          nx, [&](int l) { return (mask_[cell(l, ly, lz)] & 1) != 0; },
          [&](int l, bool v) { scratch_[cell(l, ly, lz)] = v ? 1 : 0; });
    }
  }
  for (int lx = 0; lx < nx; ++lx) {
    for (int lz = 0; lz < nz; ++lz) {
      pass(
          ny, [&](int l) { return scratch_[cell(lx, l, lz)] != 0; },
          [&](int l, bool v) {
            std::uint8_t& m = mask_[cell(lx, l, lz)];
            m = static_cast<std::uint8_t>(v ? (m | 8) : (m & ~8));
          });
    }
  }
  for (int ly = 0; ly < ny; ++ly) {
    for (int lx = 0; lx < nx; ++lx) {
      const std::uint32_t base = cell(lx, ly, 0);
      pass(
          nz, [&](int l) { return (mask_[base + l] & 8) != 0; },
          [&](int l, bool v) {
            if (v) mask_[base + l] |= 4;
          });
    }
  }
}

void RollingGrid::fit_node(Node& node, int lx, int ly, int lz) {
  std::int64_t cnt[kRadii] = {};
  std::int64_t s1[kRadii][3] = {};
  std::int64_t s2[kRadii][6] = {};
  const int k = k_max_;
  const int nx = n_[0], nz = n_[2];
  const double unit = voxel_ / static_cast<double>(kU);
  for (int b = std::max(-k, -ly); b <= std::min(k, n_[1] - 1 - ly); ++b) {
    const int py = phys(1, ly + b);
    for (int a = std::max(-k, -lx); a <= std::min(k, nx - 1 - lx); ++a) {
      const int px = phys(0, lx + a);
      const std::size_t column = static_cast<std::size_t>(py) * static_cast<std::size_t>(nx) +
                                 static_cast<std::size_t>(px);
      // Occupied voxels of the column inside the z window, from its bit mask.
      const int z0 = std::max(0, lz - k), z1 = std::min(nz - 1, lz + k);
      std::uint64_t bits = (colmask_[column] >> z0) & ((std::uint64_t{2} << (z1 - z0)) - 1);
      if (bits == 0) continue;
      const std::uint32_t* col = heads_ + column * static_cast<std::size_t>(nz);
      const int ab = std::max(std::abs(a), std::abs(b));
      for (; bits != 0; bits &= bits - 1) {
        const int z = z0 + __builtin_ctzll(bits);
        const int c = z - lz;
        const std::uint32_t ni = col[z];
        const VoxelMoments& m = nodes_[ni].m;
        const std::int64_t n = m.count;
        const std::int64_t d[3] = {std::int64_t{a} * kU, std::int64_t{b} * kU,
                                   std::int64_t{c} * kU};
        const std::int64_t q1[3] = {m.s1[0], m.s1[1], m.s1[2]};
        const std::int64_t t1[3] = {q1[0] + n * d[0], q1[1] + n * d[1], q1[2] + n * d[2]};
        const std::int64_t t2[6] = {
            m.s2[0] + 2 * q1[0] * d[0] + n * d[0] * d[0],
            m.s2[1] + q1[0] * d[1] + d[0] * q1[1] + n * d[0] * d[1],
            m.s2[2] + q1[0] * d[2] + d[0] * q1[2] + n * d[0] * d[2],
            m.s2[3] + 2 * q1[1] * d[1] + n * d[1] * d[1],
            m.s2[4] + q1[1] * d[2] + d[1] * q1[2] + n * d[1] * d[2],
            m.s2[5] + 2 * q1[2] * d[2] + n * d[2] * d[2],
        };
        // Each neighbour goes into the shell of the smallest radius covering it; the sums per
        // radius are the shells' running totals, below.
        const int cheb = std::max(ab, std::abs(c));
        if (cheb == 0) {
          double o1[3], o2[6];
          for (int i = 0; i < 3; ++i) o1[i] = static_cast<double>(t1[i]) * unit;
          for (int i = 0; i < 6; ++i) o2[i] = static_cast<double>(t2[i]) * unit * unit;
          node.own = fit_plane(static_cast<double>(n), o1, o2, own_planes_);
        }
        int r = 0;
        while (cheb > k_[r]) ++r;
        cnt[r] += n;
        for (int i = 0; i < 3; ++i) s1[r][i] += t1[i];
        for (int i = 0; i < 6; ++i) s2[r][i] += t2[i];
      }
    }
  }
  for (int r = 1; r < kRadii; ++r) {
    cnt[r] += cnt[r - 1];
    for (int i = 0; i < 3; ++i) s1[r][i] += s1[r - 1][i];
    for (int i = 0; i < 6; ++i) s2[r][i] += s2[r - 1][i];
  }
  for (int r = 0; r < kRadii; ++r) {
    double d1[3], d2[6];
    for (int i = 0; i < 3; ++i) d1[i] = static_cast<double>(s1[r][i]) * unit;
    for (int i = 0; i < 6; ++i) d2[i] = static_cast<double>(s2[r][i]) * unit * unit;
    node.fit[r] = fit_plane(static_cast<double>(cnt[r]), d1, d2, planes_);
  }
}

void RollingGrid::logical_of(std::uint32_t cell, int l[3]) const {
  std::uint32_t s[3];
  slices_of(cell, s);
  for (int a = 0; a < 2; ++a) {
    int v = static_cast<int>(s[a]) - origin_[a];
    if (v < 0) v += n_[a];
    l[a] = v;
  }
  l[2] = static_cast<int>(s[2]);
}

void RollingGrid::begin_fits() {
  dilate_seeds();
  // Snapshot: bit 2 marks the voxels of this pass; bits 0 and 1 start collecting the next one.
  for (std::uint32_t c = 0; c < cells_; ++c) {
    mask_[c] = static_cast<std::uint8_t>((mask_[c] & 6) != 0 ? 4 : 0);
  }
  fitting_ = true;
  fit_next_ = 0;
}

bool RollingGrid::fit_step(std::uint32_t max_fits, std::uint32_t& fitted) {
  fitted = 0;
  if (!fitting_) return true;
  for (; fit_next_ < max_nodes_; ++fit_next_) {
    Node& node = nodes_[fit_next_];
    if (node.cell == kNone || (mask_[node.cell] & 4) == 0) continue;
    if (fitted == max_fits) return false;
    int l[3];
    logical_of(node.cell, l);
    fit_node(node, l[0], l[1], l[2]);
    mask_[node.cell] &= static_cast<std::uint8_t>(~4);
    ++fitted;
    ++counters_.fits;
  }
  fitting_ = false;
  return true;
}

std::uint32_t RollingGrid::update_fits() {
  begin_fits();
  std::uint32_t fitted = 0;
  fit_step(0xFFFFFFFFU, fitted);
  return fitted;
}

std::uint32_t RollingGrid::fit_all() {
  // Every occupied voxel joins the pass; changes collected so far are dropped with the rest.
  std::memset(mask_, 0, cells_);
  for (std::uint32_t i = 0; i < max_nodes_; ++i) {
    if (nodes_[i].cell != kNone) mask_[nodes_[i].cell] = 4;
  }
  fitting_ = true;
  fit_next_ = 0;
  std::uint32_t fitted = 0;
  fit_step(0xFFFFFFFFU, fitted);
  return fitted;
}

std::uint32_t RollingGrid::slice_count(int axis, int logical) const {
  const int p = axis == 2 ? logical : phys(axis, logical);
  std::uint32_t c = 0;
  for (std::uint32_t n = slice_head_[axis][p]; n != kNone; n = nodes_[n].next[axis]) ++c;
  return c;
}

bool RollingGrid::check_invariants() const {
  std::uint32_t in_heads = 0;
  for (std::uint32_t c = 0; c < cells_; ++c) {
    const std::uint32_t n = heads_[c];
    if (n == kNone) continue;
    if (n >= max_nodes_ || nodes_[n].cell != c || nodes_[n].m.count == 0) return false;
    ++in_heads;
  }
  if (in_heads != used_ || free_top_ + used_ != max_nodes_) return false;
  const auto nz = static_cast<std::uint32_t>(n_[2]);
  for (std::uint32_t c = 0; c < cells_; ++c) {
    const bool bit = ((colmask_[c / nz] >> (c % nz)) & 1U) != 0;
    if (bit != (heads_[c] != kNone)) return false;
  }
  for (int a = 0; a < 3; ++a) {
    std::uint32_t total = 0;
    for (int p = 0; p < n_[a]; ++p) {
      std::uint32_t prev = kNone;
      for (std::uint32_t n = slice_head_[a][p]; n != kNone; n = nodes_[n].next[a]) {
        std::uint32_t s[3];
        slices_of(nodes_[n].cell, s);
        if (nodes_[n].cell == kNone || s[a] != static_cast<std::uint32_t>(p) ||
            nodes_[n].prev[a] != prev || ++total > used_) {
          return false;
        }
        prev = n;
      }
    }
    if (total != used_) return false;
  }
  return true;
}

}  // namespace strider::perception
