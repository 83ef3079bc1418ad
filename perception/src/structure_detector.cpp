#include "strider/perception/structures.hpp"

#include <algorithm>
#include <cmath>

#include "strider/perception/stream_map.hpp"
#include "structure_angles.hpp"

// Door and stair detection on a chunk (the detector); the structure map and the labeller are in
// structure_map.cpp.
namespace strider::perception {

using detail::kPi;
using detail::wrap_pi;

namespace {

constexpr double kHalfPi = 0.5 * kPi;
constexpr int kMaxPlateaus = 64;
// A group of treads whose heights rise at least this steeply (m per m) is also climbed along
// its own slope when that is more than kAxisSnap from the walls' directions.
constexpr double kMinFlightSlope = 0.2;
constexpr double kAxisSnap = 8.0 * 3.14159265358979323846 / 180.0;
// Heights of one tread agree within this (voxel centroids of one surface, range noise).
constexpr int kLevelTolMm = 35;
// Consecutive rises agree with their mean within this.
constexpr int kRiseTolMm = 30;

int cells(double metres, double voxel) {
  return std::max(1, static_cast<int>(std::lround(metres / voxel)));
}

void sort_small(std::int16_t* v, int n) {
  for (int i = 1; i < n; ++i) {
    const std::int16_t x = v[i];
    int j = i - 1;
    for (; j >= 0 && v[j] > x; --j) v[j + 1] = v[j];
    v[j + 1] = x;
  }
}

}  // namespace

VoxelClass classify_voxel(const RollingGrid::Node& node) {
  const PlaneFit* pick = nullptr;
  if (node.own.planar()) {
    pick = &node.own;
  } else {
    for (const PlaneFit& f : node.fit) {
      if (f.planar()) {
        pick = &f;
        break;
      }
    }
  }
  if (pick == nullptr) return VoxelClass::kOther;
  if (pick->surface == Surface::kHorizontal) return VoxelClass::kHorizontal;
  if (pick->surface == Surface::kVertical) return VoxelClass::kVertical;
  return VoxelClass::kOther;
}

// ---------------------------------------------------------------------------------------------
// StructureDetector

struct StructureDetector::Component {
  int amin, amax, bmin, bmax;
  std::int32_t id;
};

bool StructureDetector::init(core::Arena& arena, const StructureParams& params, int nx, int ny,
                             int nz, double voxel, double z_min) {
  p_ = params;
  nx_ = nx;
  ny_ = ny;
  voxel_ = voxel;
  z_min_ = z_min;
  z_top_ = z_min + nz * voxel;
  if (nx < 4 || ny < 4 || voxel <= 0) return false;
  m_ = static_cast<int>(std::ceil(std::max(nx, ny) * std::sqrt(2.0))) + 2;
  const std::size_t before = arena.bytes();
  const auto ncols = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
  // One more cell than the grid: the void cell that stands for everything outside it.
  const auto mm = static_cast<std::size_t>(m_) * static_cast<std::size_t>(m_) + 1;
  const std::size_t line = 2 * static_cast<std::size_t>(m_) + 4;  // a profile, any direction
  const std::size_t pre = (static_cast<std::size_t>(m_) + 1) * static_cast<std::size_t>(m_);
  radon_nbins_ = 2 * m_ + 4;
  cols_ = arena.allocate<ColumnStats>(ncols);
  wall_x_ = arena.allocate<float>(ncols);
  wall_y_ = arena.allocate<float>(ncols);
  wall_w_ = arena.allocate<float>(ncols);
  radon_bins_ = arena.allocate<float>(static_cast<std::size_t>(radon_nbins_));
  r_wall_ = arena.allocate<float>(mm);
  r_vert_ = arena.allocate<float>(mm);
  r_floor_ = arena.allocate<float>(mm);
  r_tread_ = arena.allocate<std::int16_t>(mm);
  r_in_ = arena.allocate<std::uint8_t>(mm);
  pre_line_ = arena.allocate<float>(pre);
  pre_clear_ = arena.allocate<float>(pre);
  pre_floor_a_ = arena.allocate<float>(pre);
  pre_floor_b_ = arena.allocate<float>(pre);
  best_ = arena.allocate<float>(mm);
  best_w_ = arena.allocate<std::uint8_t>(mm);
  line_wall_ = arena.allocate<std::uint8_t>(static_cast<std::size_t>(m_));
  label_ = arena.allocate<std::int32_t>(mm);
  queue_ = arena.allocate<std::int32_t>(mm);
  row_vals_ = arena.allocate<std::int16_t>(line);
  profile_ = arena.allocate<std::int16_t>(line);
  profile_v_ = arena.allocate<float>(line);
  if (cols_ == nullptr || wall_x_ == nullptr || wall_y_ == nullptr || wall_w_ == nullptr ||
      radon_bins_ == nullptr || r_wall_ == nullptr || r_vert_ == nullptr || r_floor_ == nullptr ||
      r_tread_ == nullptr || r_in_ == nullptr || pre_line_ == nullptr || pre_clear_ == nullptr ||
      pre_floor_a_ == nullptr || pre_floor_b_ == nullptr || best_ == nullptr ||
      best_w_ == nullptr || line_wall_ == nullptr || label_ == nullptr || queue_ == nullptr ||
      row_vals_ == nullptr || profile_ == nullptr || profile_v_ == nullptr) {
    return false;
  }
  // The door filter bank: one top-hat per opening width, a cell apart.
  n_widths_ = 0;
  for (int w = cells(params.door_min_width, voxel); w <= cells(params.door_max_width, voxel); ++w) {
    if (n_widths_ == static_cast<int>(std::size(widths_))) return false;
    widths_[n_widths_++] = w;
  }
  bytes_ = arena.bytes() - before;
  const std::size_t v = mm - 1;
  r_wall_[v] = r_vert_[v] = r_floor_[v] = 0;
  r_tread_[v] = -1;
  r_in_[v] = 0;
  clear_histograms();
  return n_widths_ > 0;
}

void StructureDetector::clear_histograms() {
  std::fill(cols_, cols_ + static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_),
            ColumnStats{});
}

void StructureDetector::build_histograms(const RollingGrid& g) {
  clear_histograms();
  set_origin(static_cast<double>(g.gx0()) * g.voxel(), static_cast<double>(g.gy0()) * g.voxel());
  const double v = g.voxel();
  const double unit = v / static_cast<double>(RollingGrid::kUnitsPerVoxel);
  const int nz = g.nz();
  const int nx = std::min(nx_, g.nx()), ny = std::min(ny_, g.ny());
  for (int ly = 0; ly < ny; ++ly) {
    for (int lx = 0; lx < nx; ++lx) {
      ColumnStats& c = column(lx, ly);
      for (int lz = 0; lz < nz; ++lz) {
        const RollingGrid::Node* n = g.node_at(lx, ly, lz);
        if (n == nullptr) continue;
        const VoxelClass cls = classify_voxel(*n);
        if (cls == VoxelClass::kVertical) {
          if (c.vertical < 255) ++c.vertical;
          c.vertical_top = static_cast<std::uint8_t>(std::min(lz + 1, 255));
        } else if (cls == VoxelClass::kHorizontal) {
          const double z = g.z_min() + (lz + 0.5) * v +
                           static_cast<double>(n->m.s1[2]) * unit / static_cast<double>(n->m.count);
          if (z < p_.floor_max_z) {
            c.floor = 1;
          } else {
            c.tread_mm = static_cast<std::int16_t>(std::lround(std::min(z, 30.0) * 1000.0));
          }
        }
      }
    }
  }
}

double StructureDetector::radon_score(double theta) const {
  // Lines along theta and along theta + 90 degrees: project on both normals; a direction that
  // lines the walls up piles their cells into few bins (a large sum of squares).
  const double c = std::cos(theta), s = std::sin(theta);
  const int half = radon_nbins_ / 4;
  float* bins = radon_bins_;
  std::fill(bins, bins + radon_nbins_, 0.0F);
  const double inv = 1.0 / voxel_;
  for (std::size_t i = 0; i < n_wall_; ++i) {
    const double x = wall_x_[i], y = wall_y_[i];
    const int b0 = static_cast<int>(std::floor((-s * x + c * y) * inv)) + half;
    const int b1 = static_cast<int>(std::floor((c * x + s * y) * inv)) + half;
    if (b0 >= 0 && b0 < 2 * half) bins[b0] += wall_w_[i];
    if (b1 >= 0 && b1 < 2 * half) bins[2 * half + b1] += wall_w_[i];
  }
  double sum = 0;
  for (int i = 0; i < 4 * half; ++i) sum += static_cast<double>(bins[i]) * bins[i];
  return sum;
}

double StructureDetector::radon_direction() {
  // Wall cells relative to the grid centre, weighted by how much wall stands on them.
  n_wall_ = 0;
  const double cx = 0.5 * nx_ * voxel_, cy = 0.5 * ny_ * voxel_;
  const double full = std::max(1.0, p_.wall_full / voxel_);
  for (int iy = 0; iy < ny_; ++iy) {
    for (int ix = 0; ix < nx_; ++ix) {
      const ColumnStats& c = column(ix, iy);
      if (c.vertical == 0) continue;
      wall_x_[n_wall_] = static_cast<float>((ix + 0.5) * voxel_ - cx);
      wall_y_[n_wall_] = static_cast<float>((iy + 0.5) * voxel_ - cy);
      wall_w_[n_wall_] = static_cast<float>(std::min(1.0, c.vertical / full));
      ++n_wall_;
    }
  }
  if (n_wall_ == 0) return 0.0;
  const double coarse = p_.radon_coarse_deg * kPi / 180.0;
  const double fine = p_.radon_fine_deg * kPi / 180.0;
  double best = 0, best_score = -1;
  for (double t = 0; t < kHalfPi - 1e-9; t += coarse) {
    const double sc = radon_score(t);
    if (sc > best_score) {
      best_score = sc;
      best = t;
    }
  }
  const double centre = best;
  for (double t = centre - coarse; t <= centre + coarse + 1e-9; t += fine) {
    const double sc = radon_score(t);
    if (sc > best_score) {
      best_score = sc;
      best = t;
    }
  }
  best = std::fmod(best, kHalfPi);
  if (best < 0) best += kHalfPi;
  return best;
}

void StructureDetector::to_world(double a, double b, double& x, double& y) const {
  // (a, b): continuous rotated-grid coordinates in cells.
  const double u = (a - 0.5 * m_) * voxel_, w = (b - 0.5 * m_) * voxel_;
  const double c = std::cos(theta_), s = std::sin(theta_);
  x = x0_ + 0.5 * nx_ * voxel_ + c * u - s * w;
  y = y0_ + 0.5 * ny_ * voxel_ + s * u + c * w;
}

void StructureDetector::rotate() {
  const double full = std::max(1.0, p_.wall_full / voxel_);
  const double c = std::cos(theta_), s = std::sin(theta_);
  const double cx = 0.5 * nx_, cy = 0.5 * ny_;
  // A wall's highest vertical voxel must hold door_wall_height (or be the grid's top layer).
  const int layers = static_cast<int>(std::lround((z_top_ - z_min_) / voxel_));
  const int tall = std::clamp(
      static_cast<int>(std::floor((p_.door_wall_height - z_min_) / voxel_)) + 1, 1, layers);
  for (int b = 0; b < m_; ++b) {
    for (int a = 0; a < m_; ++a) {
      const double u = a + 0.5 - 0.5 * m_, w = b + 0.5 - 0.5 * m_;
      const int ix = static_cast<int>(std::floor(cx + c * u - s * w));
      const int iy = static_cast<int>(std::floor(cy + s * u + c * w));
      const std::size_t i = ridx(a, b);
      if (ix < 0 || iy < 0 || ix >= nx_ || iy >= ny_) {
        r_wall_[i] = 0;
        r_vert_[i] = 0;
        r_floor_[i] = 0;
        r_tread_[i] = -1;
        r_in_[i] = 0;
        continue;
      }
      const ColumnStats& col = column(ix, iy);
      r_vert_[i] = static_cast<float>(std::min(1.0, col.vertical / full));
      r_wall_[i] = col.vertical_top >= tall ? r_vert_[i] : 0.0F;
      r_floor_[i] = col.floor != 0 ? 1.0F : 0.0F;
      r_tread_[i] = col.tread_mm;
      r_in_[i] = 1;
    }
  }
}

void StructureDetector::detect() {
  ++counters_.chunks;
  n_doors_ = 0;
  n_stairs_ = 0;
  n_refuted_ = 0;
  theta_ = radon_direction();
  rotate();
  find_doors();
  find_stairs();
}

void StructureDetector::find_doors() {
  const int m = m_;
  const int jamb = cells(p_.door_jamb, voxel_);
  const int clear = cells(p_.door_clearance, voxel_);
  const int depth = cells(p_.door_floor_depth, voxel_);
  const int nms = cells(p_.nms_radius, voxel_);
  const std::size_t stride = static_cast<std::size_t>(m) + 1;
  struct Cand {
    float score;
    float a, b;
    int orient;
    double width;  // m
  };
  Cand cand[kMaxCandidates * 2];
  int n_cand = 0;
  for (int orient = 0; orient < 2; ++orient) {
    // Orientation 0: walls along a (rotated rows); 1: along b. (along, across) -> cell.
    auto at = [&](int along, int across) {
      return orient == 0 ? ridx(along, across) : ridx(across, along);
    };
    // Only lines with a tall wall on or next to them can hold a door.
    for (int b = 0; b < m; ++b) {
      std::uint8_t any = 0;
      for (int a = 0; a < m && any == 0; ++a) any = r_wall_[at(a, b)] > 0 ? 1 : 0;
      line_wall_[b] = any;
    }
    auto door_line = [&](int b) {
      return line_wall_[b] != 0 || (b > 0 && line_wall_[b - 1] != 0) ||
             (b + 1 < m && line_wall_[b + 1] != 0);
    };
    // Prefix sums along each line of the maps dilated across it.
    for (int b = 0; b < m; ++b) {
      if (!door_line(b)) continue;
      float* pl = pre_line_ + static_cast<std::size_t>(b) * stride;
      float* pc = pre_clear_ + static_cast<std::size_t>(b) * stride;
      float* pa = pre_floor_a_ + static_cast<std::size_t>(b) * stride;
      float* pb = pre_floor_b_ + static_cast<std::size_t>(b) * stride;
      pl[0] = pc[0] = pa[0] = pb[0] = 0;
      for (int a = 0; a < m; ++a) {
        float line = 0, cl = 0, fa = 0, fb = 0;
        for (int d = -clear; d <= clear; ++d) {
          const int bb = b + d;
          if (bb < 0 || bb >= m) continue;
          cl = std::max(cl, r_vert_[at(a, bb)]);
          if (d >= -1 && d <= 1) line = std::max(line, r_wall_[at(a, bb)]);
        }
        for (int d = 2; d <= depth + 1; ++d) {
          if (b + d < m) fa = std::max(fa, r_floor_[at(a, b + d)]);
          if (b - d >= 0) fb = std::max(fb, r_floor_[at(a, b - d)]);
        }
        pl[a + 1] = pl[a] + line;
        pc[a + 1] = pc[a] + cl;
        pa[a + 1] = pa[a] + fa;
        pb[a + 1] = pb[a] + fb;
      }
    }
    std::fill(best_, best_ + static_cast<std::size_t>(m) * static_cast<std::size_t>(m), 0.0F);
    for (int b = 0; b < m; ++b) {
      if (!door_line(b)) continue;
      const std::size_t row = static_cast<std::size_t>(b) * stride;
      auto mean = [&](const float* p, int lo, int hi) {  // over [lo, hi]
        return (p[row + static_cast<std::size_t>(hi) + 1] - p[row + static_cast<std::size_t>(lo)]) /
               static_cast<float>(hi - lo + 1);
      };
      for (int k = 0; k < n_widths_; ++k) {
        const int wg = widths_[k];
        for (int a0 = jamb; a0 + wg + jamb <= m; ++a0) {
          // Gap cells [a0, a0 + wg); its edge cells may hold the jambs, so the inside is
          // [a0 + 1, a0 + wg - 2]. Walls: jamb cells either side.
          const float left = mean(pre_line_, a0 - jamb, a0 - 1);
          const float right = mean(pre_line_, a0 + wg, a0 + wg + jamb - 1);
          const float gap_v = mean(pre_clear_, a0 + 1, a0 + wg - 2);
          const float rv = std::clamp(std::min(left, right) - gap_v, 0.0F, 1.0F);
          if (rv <= 0) continue;
          const float rh = std::min(mean(pre_floor_a_, a0 + 1, a0 + wg - 2),
                                    mean(pre_floor_b_, a0 + 1, a0 + wg - 2));
          const float sc = std::sqrt(rv * rh);
          const int centre = a0 + wg / 2;
          const std::size_t ci = static_cast<std::size_t>(b) * static_cast<std::size_t>(m) +
                                 static_cast<std::size_t>(centre);
          if (sc >= best_[ci] && sc > 0) {  // ties: the wider opening (widths ascend)
            best_[ci] = sc;
            best_w_[ci] = static_cast<std::uint8_t>(k);
          }
        }
      }
    }
    // Local maxima above the threshold.
    const auto thr = static_cast<float>(p_.door_threshold);
    for (int b = 0; b < m; ++b) {
      for (int a = 0; a < m; ++a) {
        const std::size_t ci =
            static_cast<std::size_t>(b) * static_cast<std::size_t>(m) + static_cast<std::size_t>(a);
        const float sc = best_[ci];
        if (sc < thr) continue;
        bool peak = true;
        for (int db = -nms; db <= nms && peak; ++db) {
          for (int da = -nms; da <= nms; ++da) {
            const int aa = a + da, bb = b + db;
            if ((da == 0 && db == 0) || aa < 0 || bb < 0 || aa >= m || bb >= m) continue;
            const float o = best_[static_cast<std::size_t>(bb) * static_cast<std::size_t>(m) +
                                  static_cast<std::size_t>(aa)];
            // Ties go to the first cell in scan order.
            if (o > sc || (o == sc && (db < 0 || (db == 0 && da < 0)))) {
              peak = false;
              break;
            }
          }
        }
        if (!peak) continue;
        const int wg = widths_[best_w_[ci]];
        // Across the wall: the wall cells' mean row beside the opening (the response peaks
        // anywhere in the band of dilated rows).
        const int a0 = a - wg / 2;
        double wsum = 0, bsum = 0;
        for (int db = -1; db <= 1; ++db) {
          const int bb = b + db;
          if (bb < 0 || bb >= m) continue;
          for (int k = 0; k < jamb; ++k) {
            const int sides[2] = {a0 - 1 - k, a0 + wg + k};
            for (const int aa : sides) {
              if (aa < 0 || aa >= m) continue;
              const float w = r_wall_[at(aa, bb)];
              wsum += w;
              bsum += w * bb;
            }
          }
        }
        const double across = wsum > 0 ? bsum / wsum : b;
        // The opening itself: the wall-free cells around the centre, plus half a cell at each
        // end for the jamb's partly covered cell. A filter matches openings a cell or two
        // narrower than itself (its edge cells are free either way), so the width is measured
        // here and held to the configured range.
        const float* line = pre_line_ + static_cast<std::size_t>(b) * stride;
        auto wall_at = [&](int aa) { return line[aa + 1] - line[aa] >= 0.5F; };
        int lo = a0 + wg / 2, hi = lo;
        while (lo > 0 && !wall_at(lo - 1)) --lo;
        while (hi + 1 < m && !wall_at(hi + 1)) ++hi;
        const double open_w = (hi - lo + 2) * voxel_;
        if (open_w < p_.door_min_width - 0.5 * voxel_ ||
            open_w > p_.door_max_width + 0.5 * voxel_) {
          continue;
        }
        Cand c{sc, 0.5F * static_cast<float>(lo + hi + 1), static_cast<float>(across) + 0.5F,
               orient, open_w};
        if (n_cand < static_cast<int>(std::size(cand))) {
          cand[n_cand++] = c;
        } else {
          ++counters_.candidates_dropped;
        }
      }
    }
  }
  // Greedy suppression across both orientations, best first.
  std::sort(cand, cand + n_cand, [](const Cand& x, const Cand& y) { return x.score > y.score; });
  for (int i = 0; i < n_cand; ++i) {
    const Cand& c = cand[i];
    // Back to rotated (a, b): orientation 1 swapped the axes.
    const double ra = c.orient == 0 ? c.a : c.b;
    const double rb = c.orient == 0 ? c.b : c.a;
    double x = 0, y = 0;
    to_world(ra, rb, x, y);
    bool near = false;
    for (std::size_t j = 0; j < n_doors_ && !near; ++j) {
      near = std::hypot(doors_[j].x - x, doors_[j].y - y) < p_.nms_radius * 2.0;
    }
    if (near) continue;
    if (n_doors_ == kMaxCandidates) {
      ++counters_.candidates_dropped;
      break;
    }
    DoorCandidate& d = doors_[n_doors_++];
    d.x = x;
    d.y = y;
    d.yaw = c.orient == 0 ? theta_ : theta_ + kHalfPi;
    d.width = c.width;
    d.score = c.score;
    ++counters_.door_candidates;
  }
}

void StructureDetector::find_stairs() {
  const int m = m_;
  const auto mm = static_cast<std::size_t>(m) * static_cast<std::size_t>(m) + 1;  // + void
  std::fill(label_, label_ + mm, -1);
  const auto raised = static_cast<std::int16_t>(std::lround(p_.floor_max_z * 1000.0));
  const int min_cells = 2 * cells(p_.stair_min_width, voxel_);
  std::int32_t next_id = 0;
  for (int b0 = 0; b0 < m; ++b0) {
    for (int a0 = 0; a0 < m; ++a0) {
      const std::size_t s = ridx(a0, b0);
      if (label_[s] >= 0 || r_tread_[s] < raised) continue;
      // Flood fill one group of raised treads (4-neighbours).
      Component comp{a0, a0, b0, b0, next_id++};
      std::size_t head = 0, tail = 0;
      queue_[tail++] = static_cast<std::int32_t>(s);
      label_[s] = comp.id;
      while (head < tail) {
        const std::int32_t q = queue_[head++];
        const int a = q % m, b = q / m;
        comp.amin = std::min(comp.amin, a);
        comp.amax = std::max(comp.amax, a);
        comp.bmin = std::min(comp.bmin, b);
        comp.bmax = std::max(comp.bmax, b);
        // Neighbours up to two cells along the axes: a riser row without horizontal voxels
        // does not split a flight.
        const int na[12] = {a - 1, a + 1, a, a, a - 2, a + 2, a, a, a - 1, a + 1, a - 1, a + 1};
        const int nb[12] = {b, b, b - 1, b + 1, b, b, b - 2, b + 2, b - 1, b - 1, b + 1, b + 1};
        for (int k = 0; k < 12; ++k) {
          if (na[k] < 0 || nb[k] < 0 || na[k] >= m || nb[k] >= m) continue;
          const std::size_t t = ridx(na[k], nb[k]);
          if (label_[t] >= 0 || r_tread_[t] < raised) continue;
          label_[t] = comp.id;
          queue_[tail++] = static_cast<std::int32_t>(t);
        }
      }
      if (tail < static_cast<std::size_t>(min_cells)) continue;
      ++counters_.stair_components;
      // Directions to climb along: the four of the walls, and the group's own slope (a least
      // squares plane through its tread heights) where that points elsewhere, for a flight
      // that does not run along the walls.
      double dirs[5] = {0.0, kHalfPi, kPi, 3.0 * kHalfPi, 0.0};
      int n_dirs = 4;
      double phi = 0;
      if (own_slope(tail, phi)) dirs[n_dirs++] = phi;
      StairCandidate best{};
      bool found = false;
      for (int k = 0; k < n_dirs; ++k) {
        StairCandidate c{};
        if (analyse_flight(comp, dirs[k], c) && (!found || c.score > best.score)) {
          best = c;
          found = true;
        } else if (c.refuted && n_refuted_ < kMaxCandidates) {
          refuted_[n_refuted_++] = c;
        }
      }
      if (!found) continue;
      if (n_stairs_ == kMaxCandidates) {
        ++counters_.candidates_dropped;
        continue;
      }
      stairs_[n_stairs_++] = best;
      ++counters_.stair_candidates;
    }
  }
}

bool StructureDetector::own_slope(std::size_t cells_in_queue, double& phi) const {
  // Least-squares plane through the tread heights of the group's cells (queue_[0, n)).
  const int m = m_;
  auto qa = [&](std::size_t q) { return static_cast<double>(queue_[q] % m); };
  auto qb = [&](std::size_t q) {
    const int row = queue_[q] / m;
    return static_cast<double>(row);
  };
  auto qt = [&](std::size_t q) { return r_tread_[static_cast<std::size_t>(queue_[q])]; };
  double sa = 0, sb = 0, st = 0;
  for (std::size_t q = 0; q < cells_in_queue; ++q) {
    sa += qa(q);
    sb += qb(q);
    st += qt(q);
  }
  const double n = static_cast<double>(cells_in_queue);
  const double ma = sa / n, mb = sb / n, mt = st / n;
  double saa = 0, sab = 0, sbb = 0, sat = 0, sbt = 0;
  for (std::size_t q = 0; q < cells_in_queue; ++q) {
    const double da = qa(q) - ma, db = qb(q) - mb, dt = qt(q) - mt;
    saa += da * da;
    sab += da * db;
    sbb += db * db;
    sat += da * dt;
    sbt += db * dt;
  }
  const double det = saa * sbb - sab * sab;
  if (det <= 1e-9) return false;
  const double ga = (sbb * sat - sab * sbt) / det, gb = (saa * sbt - sab * sat) / det;
  const double slope = std::hypot(ga, gb) / (voxel_ * 1000.0);  // rise over run
  phi = std::atan2(gb, ga);
  double off = std::fmod(std::fabs(phi), kHalfPi);
  off = std::min(off, kHalfPi - off);
  return slope >= kMinFlightSlope && off > kAxisSnap;
}

bool StructureDetector::analyse_flight(const Component& c, double phi, StairCandidate& out) {
  // A frame whose rows climb along phi (in the rotated grid), centred on the group's box: row
  // r, lateral l, in cells; cell(r, l) samples the rotated grid at the nearest cell (the void
  // cell outside it). Along the grid's axes this is the grid itself.
  auto snap = [](double v) { return std::fabs(v) < 1e-9 ? 0.0 : v; };
  const double ca = snap(std::cos(phi)), sa = snap(std::sin(phi));
  const double ac = 0.5 * (c.amin + c.amax), bc = 0.5 * (c.bmin + c.bmax);
  const double ha = 0.5 * (c.amax - c.amin) + 1.0, hb = 0.5 * (c.bmax - c.bmin) + 1.0;
  const int r_half = static_cast<int>(std::ceil(std::fabs(ca) * ha + std::fabs(sa) * hb));
  const int l_half = static_cast<int>(std::ceil(std::fabs(sa) * ha + std::fabs(ca) * hb));
  const int r_lo = -r_half, l_lo = -l_half, l_hi = l_half;
  const std::size_t void_cell = ridx(0, m_);
  auto cell = [&](int r, int l) {
    const auto a = static_cast<int>(std::lround(ac + r * ca - l * sa));
    const auto b = static_cast<int>(std::lround(bc + r * sa + l * ca));
    return a < 0 || b < 0 || a >= m_ || b >= m_ ? void_cell : ridx(a, b);
  };
  const int nrows = 2 * r_half + 1;
  // k-th row in the ascending direction.
  auto row_of = [&](int k) { return r_lo + k; };
  // Profile: the median tread height of the group's cells in each row.
  for (int k = 0; k < nrows; ++k) {
    const int r = row_of(k);
    int n = 0;
    for (int l = l_lo; l <= l_hi; ++l) {
      const std::size_t i = cell(r, l);
      if (label_[i] == c.id) row_vals_[n++] = r_tread_[i];
    }
    if (n == 0) {
      profile_[k] = -1;
      continue;
    }
    sort_small(row_vals_, n);
    profile_[k] = row_vals_[n / 2];
  }
  // Plateaus: runs of rows at one height (a one-row hole is bridged: a riser row often holds
  // no horizontal voxel).
  struct Plateau {
    int k0, k1;
    double level;
  };
  Plateau pl[kMaxPlateaus];
  int np = 0;
  double sum = 0;
  int cnt = 0;
  for (int k = 0; k < nrows; ++k) {
    const int v = profile_[k];
    if (v < 0) {
      if (cnt > 0 && k - pl[np - 1].k1 > 1) cnt = 0;  // the hole ends the plateau
      continue;
    }
    if (cnt > 0 && std::fabs(v - sum / cnt) <= kLevelTolMm) {
      sum += v;
      ++cnt;
      pl[np - 1].k1 = k;
      pl[np - 1].level = sum / cnt;
      continue;
    }
    if (np == kMaxPlateaus) break;
    pl[np++] = Plateau{k, k, static_cast<double>(v)};
    sum = v;
    cnt = 1;
  }
  // The longest chain of plateaus that climb one rise each, a run apart.
  const double v_mm = voxel_ * 1000.0;
  const double rise_lo = p_.rise_min * 1000.0 - kRiseTolMm,
               rise_hi = p_.rise_max * 1000.0 + kRiseTolMm;
  const double run_lo = p_.run_min - voxel_, run_hi = p_.run_max + voxel_;
  int best_i = 0, best_n = 0;
  // A tread may be seen only in part (its front or its back hidden): a run is measured from
  // tread start to start or end to end, whichever is in range.
  auto spaced = [&](int rows) {
    const double spacing = rows * voxel_;
    return spacing >= run_lo && spacing <= run_hi;
  };
  auto climbs = [&](const Plateau& lo, const Plateau& hi) {
    const double d = hi.level - lo.level;
    return d >= rise_lo && d <= rise_hi && (spaced(hi.k0 - lo.k0) || spaced(hi.k1 - lo.k1)) &&
           hi.k0 - lo.k1 <= 3;
  };
  // A one-row plateau between two treads one rise apart is a riser row whose cells mix the
  // two heights: dropped.
  int kept = 0;
  for (int i = 0; i < np; ++i) {
    if (pl[i].k0 == pl[i].k1 && kept > 0 && i + 1 < np && climbs(pl[kept - 1], pl[i + 1]) &&
        !(climbs(pl[kept - 1], pl[i]) && climbs(pl[i], pl[i + 1]))) {
      continue;
    }
    pl[kept++] = pl[i];
  }
  np = kept;
  for (int i = 0; i < np;) {
    int j = i;
    while (j + 1 < np && climbs(pl[j], pl[j + 1])) ++j;
    if (j - i + 1 > best_n) {
      best_n = j - i + 1;
      best_i = i;
    }
    i = j + 1;
  }
  if (best_n < 3) {
    if (best_n >= 1 && np > 0) ++counters_.stair_few_steps;
    return false;
  }
  {
    // The rise is the chain's median step; a tread at the chain's end seen only at a grazing
    // angle (near the sensor's height) can be off by more, so the longest stretch of steps
    // that agree with the median is kept.
    std::int16_t d[kMaxPlateaus];
    const int nd = best_n - 1;
    for (int i = 0; i < nd; ++i) {
      d[i] =
          static_cast<std::int16_t>(std::lround(pl[best_i + i + 1].level - pl[best_i + i].level));
    }
    std::int16_t sorted[kMaxPlateaus];
    std::copy(d, d + nd, sorted);
    sort_small(sorted, nd);
    const int median = sorted[nd / 2];
    int run_i = 0, run_n = 0;
    for (int i = 0; i < nd;) {
      int j = i;
      while (j < nd && std::abs(d[j] - median) <= kRiseTolMm) ++j;
      if (j - i > run_n) {
        run_n = j - i;
        run_i = i;
      }
      i = j + 1;
    }
    best_i += run_i;
    best_n = run_n + 1;
  }
  if (best_n < 3) {
    ++counters_.stair_few_steps;
    return false;
  }
  const Plateau& first = pl[best_i];
  const Plateau& last = pl[best_i + best_n - 1];
  const double rise = (last.level - first.level) / (best_n - 1);  // mm
  const double run = 0.5 * ((last.k0 - first.k0) + (last.k1 - first.k1)) * voxel_ / (best_n - 1);
  bool regular = rise >= p_.rise_min * 1000.0 - 10.0 && rise <= p_.rise_max * 1000.0 + 10.0 &&
                 run >= p_.run_min - 0.03 && run <= p_.run_max + 0.03;
  for (int i = best_i; i + 1 < best_i + best_n && regular; ++i) {
    const double d = pl[i + 1].level - pl[i].level;
    const double s0 = (pl[i + 1].k0 - pl[i].k0) * voxel_, s1 = (pl[i + 1].k1 - pl[i].k1) * voxel_;
    // Rows quantise a run to a voxel and a tread seen in part moves one end by another.
    const double tol = 2.0 * voxel_;
    regular = std::fabs(d - rise) <= kRiseTolMm &&
              (std::fabs(s0 - run) <= tol || std::fabs(s1 - run) <= tol);
  }
  // The treads stand on the floor: the lowest seen is a whole number of rises up.
  const double m_first = std::round(first.level / rise);
  regular = regular && m_first >= 1 && std::fabs(first.level - m_first * rise) <= 40.0;
  if (!regular) {
    ++counters_.stair_irregular;
    return false;
  }
  const auto steps = static_cast<std::uint32_t>(std::lround(last.level / rise));
  // Width: lateral positions where most rows of the chain hold a tread at their row's level.
  const int k0 = first.k0, k1 = last.k1;
  auto level_at = [&](int k) {
    for (int i = best_i; i < best_i + best_n; ++i) {
      const int end = i + 1 < best_i + best_n ? pl[i + 1].k0 - 1 : pl[i].k1;
      if (k >= pl[i].k0 && k <= end) return pl[i].level;
    }
    return -1.0;
  };
  int run_start = -1, best_run = 0, best_l0 = 0, cur = 0;
  std::uint32_t matched = 0, looked = 0;
  for (int l = l_lo; l <= l_hi + 1; ++l) {
    int good = 0, rows = 0;
    if (l <= l_hi) {
      for (int k = k0; k <= k1; ++k) {
        const double lev = level_at(k);
        if (lev < 0) continue;
        ++rows;
        const std::int16_t t = r_tread_[cell(row_of(k), l)];
        if (t >= 0 && std::fabs(t - lev) <= kLevelTolMm) ++good;
      }
    }
    if (l <= l_hi && rows > 0 && 2 * good >= rows) {
      if (cur == 0) run_start = l;
      ++cur;
      if (cur > best_run) {
        best_run = cur;
        best_l0 = run_start;
      }
    } else {
      cur = 0;
    }
  }
  const double width = best_run * voxel_;
  if (width + 1e-9 < p_.stair_min_width) {
    ++counters_.stair_narrow;
    return false;
  }
  const int l0 = best_l0, l1 = best_l0 + best_run - 1;
  // Box-car on the treads: the share of the footprint holding a tread at its level.
  for (int k = k0; k <= k1; ++k) {
    const double lev = level_at(k);
    float vsum = 0;
    for (int l = l0; l <= l1; ++l) {
      const std::size_t i = cell(row_of(k), l);
      vsum += r_wall_[i];
      if (lev < 0) continue;
      ++looked;
      const std::int16_t t = r_tread_[i];
      if (t >= 0 && std::fabs(t - lev) <= kLevelTolMm) ++matched;
    }
    profile_v_[k] = vsum / static_cast<float>(l1 - l0 + 1);
  }
  const double r_h = looked > 0 ? static_cast<double>(matched) / looked : 0.0;
  // Alternating rows: risers (vertical surface or the measured rise at the row where a tread
  // starts) against the treads' insides (nothing vertical).
  double riser = 0, inside = 0;
  int n_inside = 0;
  for (int i = best_i + 1; i < best_i + best_n; ++i) {
    const int kr = pl[i].k0;
    float v = profile_v_[kr];
    if (kr > k0) v = std::max(v, profile_v_[kr - 1]);
    const double d = pl[i].level - pl[i - 1].level;
    const double jump = std::fabs(d - rise) <= kRiseTolMm ? 1.0 : 0.0;
    riser += std::max(static_cast<double>(std::min(v, 1.0F)), jump);
    for (int k = pl[i].k0 + 1; k < pl[i].k1; ++k) {
      inside += profile_v_[k];
      ++n_inside;
    }
  }
  const double r_v =
      std::clamp(riser / (best_n - 1) - (n_inside > 0 ? inside / n_inside : 0.0), 0.0, 1.0);
  const double score = std::sqrt(r_v * r_h);
  // Open top: the chunk ends before the flight does (the rows past the last tread are
  // outside the rolling grid) or the next tread would stand above the grid. A top that is
  // merely unseen is not open: a stack of boxes viewed from its low end looks like that.
  bool open = last.level + rise > z_top_ * 1000.0 - 0.5 * v_mm;
  // Ends in view: floor (or something lower) seen right past the top tread.
  bool ends = false;
  {
    int outside = 0, lower = 0, total = 0;
    for (int k = k1 + 1; k <= k1 + 2; ++k) {
      const int r = row_of(k);
      for (int l = l0; l <= l1; ++l) {
        ++total;
        if (r_in_[cell(r, l)] == 0) {
          ++outside;
          continue;
        }
        const std::size_t i = cell(r, l);
        const std::int16_t t = r_tread_[i];
        if (r_floor_[i] > 0 || (t >= 0 && t < last.level - kLevelTolMm)) ++lower;
      }
    }
    open = open || 2 * outside >= total;
    ends = !open && 10 * lower >= 3 * total;
  }
  const std::uint32_t need = open ? p_.stair_min_steps_open : p_.stair_min_steps;
  // Centre of the observed footprint, back in the world.
  const double kc = 0.5 * (row_of(k0) + row_of(k1)), lc = 0.5 * (l0 + l1);
  to_world(ac + kc * ca - lc * sa + 0.5, bc + kc * sa + lc * ca + 0.5, out.x, out.y);
  if (steps < need) {
    // A regular pattern seen to end too soon: whatever it is, it is not a flight (a top that
    // is only unseen proves nothing).
    out.refuted = ends;
    ++counters_.stair_few_steps;
    return false;
  }
  if (score < p_.stair_threshold) return false;
  out.yaw = wrap_pi(theta_ + phi);
  out.steps = steps;
  out.rise = rise / 1000.0;
  out.run = run;
  out.width = width;
  out.length = (k1 - k0 + 1) * voxel_;
  out.open = open;
  out.score = score;
  return true;
}

}  // namespace strider::perception
