#include "strider/perception/occupancy_map.hpp"

#include <algorithm>
#include <cstdlib>

#include "strider/core/grid_line.hpp"

namespace strider::perception {

bool OccupancyMapper::init(core::Arena& arena, const OccupancyParams& p) {
  if (p.nx <= 0 || p.ny <= 0 || !(p.resolution > 0.0) || !(p.free_thresh < p.occupied_thresh)) {
    return false;
  }
  p_ = p;
  slope_cos_ = std::cos(p.slope_max_deg * M_PI / 180.0);
  const auto n = static_cast<std::size_t>(p.nx) * static_cast<std::size_t>(p.ny);
  const bool ok =
      visit_.init(arena, n) && visit_.resize(n) && occ_.init(arena, n) && occ_.resize(n) &&
      stamp_.init(arena, n) && stamp_.resize(n) && local_.init(arena, n) && local_.resize(n) &&
      end_stamp_.init(arena, n) && end_stamp_.resize(n) && end_hit_.init(arena, n) &&
      end_hit_.resize(n) && touched_.init(arena, n) && prob_.init(arena, n) && prob_.resize(n) &&
      grad_.init(arena, n) && grad_.resize(n) && dir_.init(arena, n) && dir_.resize(n) &&
      edge_.init(arena, n) && edge_.resize(n) && stack_.init(arena, n) && ternary_.init(arena, n) &&
      ternary_.resize(n) && (p.max_keyframes == 0 || keyframes_.init(arena, p.max_keyframes)) &&
      (p.max_keyframe_points == 0 || kf_points_.init(arena, p.max_keyframe_points));
  if (!ok) return false;
  reset();
  return true;
}

void OccupancyMapper::reset() {
  const std::size_t n = visit_.size();
  std::fill(visit_.data(), visit_.data() + n, std::uint16_t{0});
  std::fill(occ_.data(), occ_.data() + n, std::uint16_t{0});
  std::fill(prob_.data(), prob_.data() + n, -1.0F);
  std::fill(ternary_.data(), ternary_.data() + n, kMapUnknown);
  dirty_ = {0, 0, p_.nx, p_.ny};
  sweep_box_ = {};
}

namespace {

OccupancyMapper::Box merged(const OccupancyMapper::Box& a, const OccupancyMapper::Box& b) {
  if (a.empty()) return b;
  if (b.empty()) return a;
  return {std::min(a.x0, b.x0), std::min(a.y0, b.y0), std::max(a.x1, b.x1), std::max(a.y1, b.y1)};
}

}  // namespace

void OccupancyMapper::grow(int x0, int y0, int x1, int y1) {
  sweep_box_ = merged(sweep_box_, Box{x0, y0, x1, y1});
}

void OccupancyMapper::begin_sweep(double ox, double oy, double oz) {
  if (++sweep_ == 0) {  // stamps wrapped: none may look current
    std::fill(stamp_.data(), stamp_.data() + stamp_.size(), 0U);
    std::fill(end_stamp_.data(), end_stamp_.data() + end_stamp_.size(), 0U);
    sweep_ = 1;
  }
  sx_ = cell_x(ox);
  sy_ = cell_y(oy);
  oz_ = oz;
  touched_.clear();
}

void OccupancyMapper::bump(std::size_t c, bool hit) {
  if (visit_[c] == 0xFFFF) {  // saturated: halve both, the ratio stays
    visit_[c] = static_cast<std::uint16_t>(visit_[c] / 2);
    occ_[c] = static_cast<std::uint16_t>(occ_[c] / 2);
  }
  ++visit_[c];
  if (hit) ++occ_[c];
}

// Inlined: the ray casts' inner loop is this per cell.
[[gnu::always_inline]] inline void OccupancyMapper::visit(std::size_t c, bool hit) {
  if (!p_.local_counters) {
    bump(c, hit);
    return;
  }
  if (stamp_[c] != sweep_) {
    stamp_[c] = sweep_;
    local_[c] = 0;
    (void)touched_.push_back(static_cast<std::uint32_t>(c));  // capacity: every cell
  }
  local_[c] = static_cast<std::uint8_t>(local_[c] | 1U | (hit ? 2U : 0U));
}

void OccupancyMapper::cast(int ex, int ey, bool hit, bool count_end) {
  ++rays_;
  const int dx = std::abs(ex - sx_), dy = -std::abs(ey - sy_);
  const int stx = sx_ < ex ? 1 : -1, sty = sy_ < ey ? 1 : -1;
  int err = dx + dy, x = sx_, y = sy_;
  if (inside(sx_, sy_) && inside(ex, ey)) {
    // Both ends on the map (so is every cell between): step the index, no bounds checks.
    std::size_t c = idx(x, y);
    const std::size_t end = idx(ex, ey);
    const auto row = static_cast<std::ptrdiff_t>(p_.nx) * sty;
    while (c != end) {
      visit(c, false);
      const int e2 = 2 * err;
      if (e2 >= dy) {
        err += dy;
        c = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(c) + stx);
      }
      if (e2 <= dx) {
        err += dx;
        c = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(c) + row);
      }
    }
    if (count_end) visit(end, hit);
    // The line's cells lie in its ends' box: the dirty region grows once per ray, not per cell.
    grow(std::min(sx_, ex), std::min(sy_, ey), std::max(sx_, ex) + 1, std::max(sy_, ey) + 1);
    return;
  }
  // A ray leaving the map: only its cells on the map count.
  core::trace_grid_line(x, y, ex, ey, [&](int cx, int cy, bool end) {
    if (!inside(cx, cy)) return;
    grow(cx, cy, cx + 1, cy + 1);
    if (!end) {
      visit(idx(cx, cy), false);
    } else if (count_end) {
      visit(idx(cx, cy), hit);
    }
  });
}

void OccupancyMapper::add(const MapPoint& pt) {
  if (!std::isfinite(pt.x) || !std::isfinite(pt.y) || !std::isfinite(pt.z)) return;
  if (pt.z > p_.max_height) return;  // overhead: says nothing about the floor plan
  bool hit = true;
  if (p_.height_threshold && pt.z < p_.floor_height) hit = false;
  if (p_.slope_threshold && std::isfinite(pt.normal_z) && std::fabs(pt.normal_z) >= slope_cos_) {
    hit = false;
  }
  const double ox = p_.origin_x + (sx_ + 0.5) * p_.resolution;
  const double oy = p_.origin_y + (sy_ + 0.5) * p_.resolution;
  double x = pt.x, y = pt.y;
  bool count_end = true;
  // hypot (a libm call, a fifth of the cost of a short ray) only near or past the cut; well
  // inside it the squared length decides the same.
  const double dx = x - ox, dy = y - oy;
  const double r2 = p_.max_range * p_.max_range;
  const double d = dx * dx + dy * dy < r2 * (1.0 - 1e-9) ? 0.0 : std::hypot(dx, dy);
  if (d > p_.max_range) {  // cut: the far end is not evidence at this range
    x = ox + (x - ox) * p_.max_range / d;
    y = oy + (y - oy) * p_.max_range / d;
    count_end = false;
  }
  const int ex = cell_x(x), ey = cell_y(y);
  if (!inside(ex, ey)) {
    ++outside_;
  } else if (count_end) {
    const std::size_t c = idx(ex, ey);
    if (end_stamp_[c] == sweep_) {
      ++duplicates_;
      if (hit && end_hit_[c] == 0) {  // an obstacle point where a floor point ended before
        end_hit_[c] = 1;
        visit(c, true);
        grow(ex, ey, ex + 1, ey + 1);
      }
      return;
    }
    end_stamp_[c] = sweep_;
    end_hit_[c] = hit ? 1 : 0;
  }
  cast(ex, ey, hit, count_end);
}

void OccupancyMapper::add_miss(double x, double y) {
  add({static_cast<float>(x), static_cast<float>(y), static_cast<float>(oz_), NAN});
}

void OccupancyMapper::end_sweep() {
  if (p_.local_counters) {
    for (std::size_t k = 0; k < touched_.size(); ++k) {
      const std::uint32_t c = touched_[k];
      bump(c, (local_[c] & 2U) != 0);
    }
    touched_.clear();
  }
  dirty_ = merged(dirty_, sweep_box_);
  sweep_box_ = {};
  ++sweeps_;
}

void OccupancyMapper::integrate_keyframe(const Keyframe& k) {
  begin_sweep(k.pose.t.x, k.pose.t.y, k.pose.t.z);
  for (std::size_t i = k.first; i < k.first + k.count; ++i) {
    const KeyframePoint& q = kf_points_[i];
    const core::Vec3 w = k.pose.apply({q.x, q.y, q.z});
    MapPoint m{static_cast<float>(w.x), static_cast<float>(w.y), static_cast<float>(w.z), NAN};
    if (std::isfinite(q.nx) && std::isfinite(q.ny) && std::isfinite(q.nz)) {
      m.normal_z = static_cast<float>(k.pose.rotate({q.nx, q.ny, q.nz}).z);
    }
    add(m);
  }
  end_sweep();
}

bool OccupancyMapper::add_keyframe(std::uint32_t id, const core::Pose3& pose,
                                   const KeyframePoint* pts, std::size_t n) {
  if (keyframes_.full() || kf_points_.size() + n > kf_points_.capacity()) return false;
  const Keyframe k{id, pose, kf_points_.size(), n};
  for (std::size_t i = 0; i < n; ++i) (void)kf_points_.push_back(pts[i]);
  (void)keyframes_.push_back(k);
  integrate_keyframe(k);
  return true;
}

bool OccupancyMapper::correct_keyframes(const KeyframePose* poses, std::size_t n) {
  // All ids first: a batch applies whole or not at all.
  for (std::size_t i = 0; i < n; ++i) {
    bool found = false;
    for (std::size_t k = 0; k < keyframes_.size() && !found; ++k)
      found = keyframes_[k].id == poses[i].id;
    if (!found) return false;
  }
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t k = 0; k < keyframes_.size(); ++k) {
      if (keyframes_[k].id == poses[i].id) keyframes_[k].pose = poses[i].pose;
    }
  }
  reset();
  for (std::size_t k = 0; k < keyframes_.size(); ++k) integrate_keyframe(keyframes_[k]);
  ++rebuilds_;
  return true;
}

OccupancyMapper::Box OccupancyMapper::compute(bool everything) {
  // A sweep still open counts too: without local counters its cells changed already.
  Box b = everything ? Box{0, 0, p_.nx, p_.ny} : merged(dirty_, sweep_box_);
  dirty_ = {};
  if (b.empty()) return b;
  // Smoothing and the edge operators read up to three cells around a changed counter.
  b = {std::max(0, b.x0 - 3), std::max(0, b.y0 - 3), std::min(p_.nx, b.x1 + 3),
       std::min(p_.ny, b.y1 + 3)};
  const std::uint32_t need =
      p_.use_visit_threshold ? std::max<std::uint32_t>(1, p_.visit_threshold) : 1;
  // The ternary value of cell c from its (smoothed) counters sv and so.
  auto decide = [&](std::size_t c, std::uint32_t sv, std::uint32_t so) {
    const float pr = visit_[c] > 0 && sv > 0
                         ? static_cast<float>(static_cast<double>(so) / static_cast<double>(sv))
                         : -1.0F;
    prob_[c] = pr;
    std::uint8_t t = kMapUnknown;
    if (visit_[c] >= need) {
      if (pr >= p_.occupied_thresh) {
        t = kMapOccupied;
      } else if (pr <= p_.free_thresh) {
        t = kMapFree;
      }
    }
    ternary_[c] = t;
  };
  // The 3 x 3 kernel (1 2 1)^T (1 2 1) over the cells on the map; integer sums (exact, as the
  // ratio needs), without bounds tests away from the map's edge.
  auto smoothed = [&](int i, int j, std::uint32_t& sv, std::uint32_t& so) {
    sv = so = 0;
    for (int dj = -1; dj <= 1; ++dj) {
      for (int di = -1; di <= 1; ++di) {
        if (!inside(i + di, j + dj)) continue;
        const std::uint32_t w = (di == 0 ? 2U : 1U) * (dj == 0 ? 2U : 1U);
        const std::size_t k = idx(i + di, j + dj);
        sv += w * visit_[k];
        so += w * occ_[k];
      }
    }
  };
  const auto nx = static_cast<std::size_t>(p_.nx);
  for (int j = b.y0; j < b.y1; ++j) {
    if (!p_.smoothing) {
      for (int i = b.x0; i < b.x1; ++i) {
        const std::size_t c = idx(i, j);
        decide(c, visit_[c], occ_[c]);
      }
      continue;
    }
    const bool inner_row = j >= 1 && j + 1 < p_.ny;
    const int i0 = std::max(b.x0, 1), i1 = std::min(b.x1, p_.nx - 1);
    for (int i = b.x0; i < b.x1; ++i) {
      if (inner_row && i == i0 && i0 < i1) {
        // The rows above, at and below j (x >= 1 here, so no index goes below a row's start).
        const std::uint16_t* v1 = visit_.data() + idx(0, j);
        const std::uint16_t* o1 = occ_.data() + idx(0, j);
        const std::uint16_t *v0 = v1 - nx, *v2 = v1 + nx, *o0 = o1 - nx, *o2 = o1 + nx;
        for (; i < i1; ++i) {
          const auto x = static_cast<std::size_t>(i);
          const std::uint32_t sv = v0[x - 1] + 2U * v0[x] + v0[x + 1] +
                                   2U * (v1[x - 1] + 2U * v1[x] + v1[x + 1]) + v2[x - 1] +
                                   2U * v2[x] + v2[x + 1];
          const std::uint32_t so = o0[x - 1] + 2U * o0[x] + o0[x + 1] +
                                   2U * (o1[x - 1] + 2U * o1[x] + o1[x + 1]) + o2[x - 1] +
                                   2U * o2[x] + o2[x + 1];
          decide(idx(i, j), sv, so);
        }
        if (i >= b.x1) break;
      }
      std::uint32_t sv = 0, so = 0;
      smoothed(i, j, sv, so);
      decide(idx(i, j), sv, so);
    }
  }
  if (p_.canny) restore_boundaries(b);
  return b;
}

// Canny on the probability image (never-visited cells read 0): Sobel, non-maximum suppression
// along the quantised gradient, hysteresis from strong edges through weak ones. For each edge
// pixel the cell on its bright side (the pixel itself or its uphill neighbour across the edge)
// is the boundary: forced occupied unless it is clearly free.
void OccupancyMapper::restore_boundaries(const Box& b) {
  auto img = [&](int i, int j) -> float {
    i = std::clamp(i, 0, p_.nx - 1);
    j = std::clamp(j, 0, p_.ny - 1);
    const float v = prob_[idx(i, j)];
    return v < 0.0F ? 0.0F : 255.0F * v;
  };
  // The same pixel by storage index, for cells a step inside the map (no clamping).
  const float* pr = prob_.data();
  auto pix = [pr](std::size_t k) {
    const float v = pr[k];
    return v < 0.0F ? 0.0F : 255.0F * v;
  };
  const auto nx = static_cast<std::size_t>(p_.nx);
  constexpr int kStep[4][2] = {{1, 0}, {1, 1}, {0, 1}, {-1, 1}};  // along the gradient
  for (int j = b.y0; j < b.y1; ++j) {
    const bool inner_row = j >= 1 && j + 1 < p_.ny;
    for (int i = b.x0; i < b.x1; ++i) {
      const std::size_t c = idx(i, j);
      float gx = 0.0F, gy = 0.0F;
      if (inner_row && i >= 1 && i + 1 < p_.nx) {
        gx = (pix(c - nx + 1) + 2 * pix(c + 1) + pix(c + nx + 1)) -
             (pix(c - nx - 1) + 2 * pix(c - 1) + pix(c + nx - 1));
        gy = (pix(c + nx - 1) + 2 * pix(c + nx) + pix(c + nx + 1)) -
             (pix(c - nx - 1) + 2 * pix(c - nx) + pix(c - nx + 1));
      } else {
        gx = (img(i + 1, j - 1) + 2 * img(i + 1, j) + img(i + 1, j + 1)) -
             (img(i - 1, j - 1) + 2 * img(i - 1, j) + img(i - 1, j + 1));
        gy = (img(i - 1, j + 1) + 2 * img(i, j + 1) + img(i + 1, j + 1)) -
             (img(i - 1, j - 1) + 2 * img(i, j - 1) + img(i + 1, j - 1));
      }
      grad_[c] = std::fabs(gx) + std::fabs(gy);
      const float ax = std::fabs(gx), ay = std::fabs(gy);
      std::uint8_t d = 0;
      if (ay <= ax * 0.4142F) {
        d = 0;
      } else if (ay >= ax * 2.4142F) {
        d = 2;
      } else {
        d = (gx > 0) == (gy > 0) ? 1 : 3;
      }
      dir_[c] = d;
    }
  }
  const auto low = static_cast<float>(p_.canny_low), high = static_cast<float>(p_.canny_high);
  stack_.clear();
  for (int j = b.y0; j < b.y1; ++j) {
    for (int i = b.x0; i < b.x1; ++i) {
      const std::size_t c = idx(i, j);
      edge_[c] = 0;
      const float g = grad_[c];
      if (g < low) continue;
      const int sx = kStep[dir_[c]][0], sy = kStep[dir_[c]][1];
      auto mag = [&](int x, int y) {
        if (x < b.x0 || y < b.y0 || x >= b.x1 || y >= b.y1) return 0.0F;
        return grad_[idx(x, y)];
      };
      if (g < mag(i + sx, j + sy) || g <= mag(i - sx, j - sy)) continue;
      edge_[c] = 1;
      if (g >= high) {
        edge_[c] = 2;
        (void)stack_.push_back(static_cast<std::uint32_t>(c));
      }
    }
  }
  while (!stack_.empty()) {
    const std::uint32_t c = stack_.back();
    stack_.pop_back();
    const int i = static_cast<int>(c % nx), j = static_cast<int>(c / nx);
    for (int dj = -1; dj <= 1; ++dj) {
      for (int di = -1; di <= 1; ++di) {
        const int x = i + di, y = j + dj;
        if (x < b.x0 || y < b.y0 || x >= b.x1 || y >= b.y1) continue;
        const std::size_t k = idx(x, y);
        if (edge_[k] == 1) {
          edge_[k] = 2;
          (void)stack_.push_back(static_cast<std::uint32_t>(k));
        }
      }
    }
  }
  for (int j = b.y0; j < b.y1; ++j) {
    for (int i = b.x0; i < b.x1; ++i) {
      if (edge_[idx(i, j)] != 2) continue;
      const int sx = kStep[dir_[idx(i, j)]][0], sy = kStep[dir_[idx(i, j)]][1];
      int bi = i, bj = j;
      float best = img(i, j);
      for (int s : {1, -1}) {
        const int x = i + s * sx, y = j + s * sy;
        if (inside(x, y) && img(x, y) > best) {
          best = img(x, y);
          bi = x;
          bj = y;
        }
      }
      const std::size_t k = idx(bi, bj);
      if (visit_[k] > 0 && prob_[k] > p_.free_thresh) ternary_[k] = kMapOccupied;
    }
  }
}

}  // namespace strider::perception
