#include "strider/perception/scan_matcher.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace strider::perception {

namespace {

struct Sample {
  double f, dfx, dfy;
};

// Catmull-Rom value and derivative between p1 (t = 0) and p2 (t = 1).
inline void hermite(const double* p, double t, double& f, double& df) {
  const double a = 0.5 * (-p[0] + 3.0 * p[1] - 3.0 * p[2] + p[3]);
  const double b = 0.5 * (2.0 * p[0] - 5.0 * p[1] + 4.0 * p[2] - p[3]);
  const double c = 0.5 * (-p[0] + p[2]);
  f = ((a * t + b) * t + c) * t + p[1];
  df = (3.0 * a * t + 2.0 * b) * t + c;
}

// Bicubic probability at continuous cell coordinates (integers at cell centres).
Sample bicubic(const GridView& g, const float* prob, double u, double v) {
  const double fu = std::floor(u), fv = std::floor(v);
  const int ix = static_cast<int>(fu), iy = static_cast<int>(fv);
  const double tx = u - fu, ty = v - fv;
  double p[4][4];
  if (ix >= 1 && iy >= 1 && ix + 2 < g.width && iy + 2 < g.height) {
    // Inside the grid (nearly every point): the 4 x 4 patch straight from its rows, without a
    // bounds test per cell.
    const auto stride = static_cast<std::size_t>(g.width);
    const std::uint8_t* row =
        g.cells + static_cast<std::size_t>(iy - 1) * stride + static_cast<std::size_t>(ix - 1);
    for (int r = 0; r < 4; ++r, row += stride) {
      for (int k = 0; k < 4; ++k) p[r][k] = prob[row[k]];
    }
  } else {
    for (int r = 0; r < 4; ++r) {
      for (int k = 0; k < 4; ++k) p[r][k] = prob[g.at(ix - 1 + k, iy - 1 + r)];
    }
  }
  double fr[4], dr[4];
  for (int r = 0; r < 4; ++r) hermite(p[r], tx, fr[r], dr[r]);
  Sample s{};
  double unused = 0.0;
  hermite(fr, ty, s.f, s.dfy);
  hermite(dr, ty, s.dfx, unused);
  return s;
}

struct Problem {
  const GridView& g;
  const Point2f* pts;
  std::size_t n;
  core::Pose2 prior;
  RefineWeights w;
};

// Cost at pose; with H and b (J^T J, J^T r) when asked.
double evaluate(const Problem& p, const core::Pose2& x, double* h, double* b) {
  const float* prob = match_table().prob;
  const double inv = 1.0 / p.g.resolution;
  const double scale = p.w.occupied / std::sqrt(static_cast<double>(std::max<std::size_t>(p.n, 1)));
  const double c = std::cos(x.yaw), s = std::sin(x.yaw);
  double cost = 0.0;
  if (h != nullptr) {
    std::fill(h, h + 9, 0.0);
    std::fill(b, b + 3, 0.0);
  }
  for (std::size_t i = 0; i < p.n; ++i) {
    const double qx = p.pts[i].x, qy = p.pts[i].y;
    const double wx = x.x + c * qx - s * qy, wy = x.y + s * qx + c * qy;
    const Sample smp =
        bicubic(p.g, prob, (wx - p.g.origin_x) * inv - 0.5, (wy - p.g.origin_y) * inv - 0.5);
    const double r = scale * (1.0 - smp.f);
    cost += r * r;
    if (h == nullptr) continue;
    const double gx = -scale * smp.dfx * inv, gy = -scale * smp.dfy * inv;
    const double j[3] = {gx, gy, gx * (-s * qx - c * qy) + gy * (c * qx - s * qy)};
    for (int a = 0; a < 3; ++a) {
      b[a] += j[a] * r;
      for (int k = 0; k < 3; ++k) h[a * 3 + k] += j[a] * j[k];
    }
  }
  const double rx = p.w.translation * (x.x - p.prior.x);
  const double ry = p.w.translation * (x.y - p.prior.y);
  const double rt = p.w.rotation * core::wrap_angle(x.yaw - p.prior.yaw);
  cost += rx * rx + ry * ry + rt * rt;
  if (h != nullptr) {
    const double wt2 = p.w.translation * p.w.translation, wr2 = p.w.rotation * p.w.rotation;
    h[0] += wt2;
    h[4] += wt2;
    h[8] += wr2;
    b[0] += p.w.translation * rx;
    b[1] += p.w.translation * ry;
    b[2] += p.w.rotation * rt;
  }
  return cost;
}

bool solve3(const double* a, const double* b, double* x) {
  const double det = a[0] * (a[4] * a[8] - a[5] * a[7]) - a[1] * (a[3] * a[8] - a[5] * a[6]) +
                     a[2] * (a[3] * a[7] - a[4] * a[6]);
  if (!(std::fabs(det) > 1e-300)) return false;
  const double inv = 1.0 / det;
  x[0] = inv * (b[0] * (a[4] * a[8] - a[5] * a[7]) - a[1] * (b[1] * a[8] - a[5] * b[2]) +
                a[2] * (b[1] * a[7] - a[4] * b[2]));
  x[1] = inv * (a[0] * (b[1] * a[8] - a[5] * b[2]) - b[0] * (a[3] * a[8] - a[5] * a[6]) +
                a[2] * (a[3] * b[2] - b[1] * a[6]));
  x[2] = inv * (a[0] * (a[4] * b[2] - b[1] * a[7]) - a[1] * (a[3] * b[2] - b[1] * a[6]) +
                b[0] * (a[3] * a[7] - a[4] * a[6]));
  return std::isfinite(x[0]) && std::isfinite(x[1]) && std::isfinite(x[2]);
}

}  // namespace

RefineResult refine_pose(const GridView& grid, const Point2f* pts, std::size_t n,
                         const core::Pose2& prior, const core::Pose2& start, const RefineWeights& w,
                         int max_iterations) {
  const Problem p{grid, pts, n, prior, w};
  RefineResult out{start, 0.0, 0};
  double h[9], b[3];
  out.cost = evaluate(p, out.pose, h, b);
  double lambda = 1e-3;
  for (int it = 0; it < max_iterations; ++it) {
    out.iterations = it + 1;
    double a[9];
    std::copy(h, h + 9, a);
    for (std::size_t k = 0; k < 3; ++k) a[k * 4] += lambda * h[k * 4] + 1e-12;
    double d[3];
    const double nb[3] = {-b[0], -b[1], -b[2]};
    if (!solve3(a, nb, d)) break;
    const core::Pose2 cand{out.pose.x + d[0], out.pose.y + d[1],
                           core::wrap_angle(out.pose.yaw + d[2])};
    double h2[9], b2[3];
    const double c2 = evaluate(p, cand, h2, b2);
    if (c2 < out.cost) {
      out.pose = cand;
      out.cost = c2;
      std::copy(h2, h2 + 9, h);
      std::copy(b2, b2 + 3, b);
      lambda = std::max(lambda * 0.3, 1e-9);
      if (std::fabs(d[0]) < 1e-5 && std::fabs(d[1]) < 1e-5 && std::fabs(d[2]) < 1e-6) break;
    } else {
      lambda *= 10.0;
      if (lambda > 1e6) break;
    }
  }
  return out;
}

float match_score(const GridView& grid, const Point2f* pts, std::size_t n,
                  const core::Pose2& pose) {
  if (n == 0) return 0.0F;
  const float* prob = match_table().prob;
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw), inv = 1.0 / grid.resolution;
  float sum = 0.0F;
  for (std::size_t i = 0; i < n; ++i) {
    const double wx = pose.x + c * pts[i].x - s * pts[i].y;
    const double wy = pose.y + s * pts[i].x + c * pts[i].y;
    sum += prob[grid.at(static_cast<int>(std::floor((wx - grid.origin_x) * inv)),
                        static_cast<int>(std::floor((wy - grid.origin_y) * inv)))];
  }
  return sum / static_cast<float>(n);
}

double angular_step(double resolution, double max_range) {
  const double r = std::max(max_range, 3.0 * resolution);
  return std::acos(1.0 - resolution * resolution / (2.0 * r * r));
}

bool PrecomputedGrid::init(core::Arena& arena, std::size_t max_cells_per_level, int depth) {
  depth_ = std::clamp(depth, 1, kMaxDepth);
  capacity_ = max_cells_per_level;
  for (int d = 0; d < depth_; ++d) {
    levels_[d] = arena.allocate<std::uint8_t>(capacity_);
    if (levels_[d] == nullptr) return false;
  }
  return true;
}

bool PrecomputedGrid::build(const GridView& grid) {
  pad_ = (1 << (depth_ - 1)) - 1;
  pw_ = grid.width + pad_;
  ph_ = grid.height + pad_;
  if (grid.empty() || static_cast<std::size_t>(pw_) * static_cast<std::size_t>(ph_) > capacity_) {
    grid_ = GridView{};
    pw_ = ph_ = 0;
    source_ = 0xffffffffU;
    return false;
  }
  grid_ = grid;
  const auto w = static_cast<std::size_t>(pw_);
  std::uint8_t* l0 = levels_[0];
  // The grid shifted by the pad, 0 (as GridView::at reads) where it has no cell: whole rows.
  const auto pad = static_cast<std::size_t>(pad_);
  const auto gw = static_cast<std::size_t>(grid.width);
  for (int y = 0; y < ph_; ++y) {
    std::uint8_t* out = l0 + static_cast<std::size_t>(y) * w;
    if (y < pad_) {
      std::memset(out, 0, w);
      continue;
    }
    std::memset(out, 0, pad);
    std::memcpy(out + pad, grid.cells + static_cast<std::size_t>(y - pad_) * gw, gw);
  }
  for (int d = 1; d < depth_; ++d) {
    const int h = 1 << (d - 1);
    const std::uint8_t* src = levels_[d - 1];
    std::uint8_t* dst = levels_[d];
    // The row's cells with a right neighbour in one loop without tests (it vectorises), the
    // last h on their own; a row with no row h below takes its own row for it (max is
    // idempotent).
    const int body = std::max(pw_ - h, 0);
    for (int y = 0; y < ph_; ++y) {
      const std::uint8_t* __restrict r0 = src + static_cast<std::size_t>(y) * w;
      const std::uint8_t* __restrict r1 =
          y + h < ph_ ? src + static_cast<std::size_t>(y + h) * w : r0;
      std::uint8_t* __restrict out = dst + static_cast<std::size_t>(y) * w;
      for (int x = 0; x < body; ++x) {
        out[x] = std::max(std::max(r0[x], r0[x + h]), std::max(r1[x], r1[x + h]));
      }
      for (int x = body; x < pw_; ++x) out[x] = std::max(r0[x], r1[x]);
    }
  }
  return true;
}

bool CorrelativeMatcher::init(core::Arena& arena, const MatcherLimits& limits) {
  limits_ = limits;
  cells_ = arena.allocate<std::int32_t>(limits.max_angles * limits.max_points * 2);
  candidates_ = arena.allocate<Candidate>(limits.max_candidates);
  flat_ = arena.allocate<std::int32_t>(limits.max_angles * limits.max_points);
  inside_ = arena.allocate<std::int32_t>(limits.max_angles);
  edge_ = arena.allocate<std::int32_t>(limits.max_angles);
  off_ = arena.allocate<std::int32_t>(limits.max_angles);
  return cells_ != nullptr && candidates_ != nullptr && flat_ != nullptr && inside_ != nullptr &&
         edge_ != nullptr && off_ != nullptr;
}

int CorrelativeMatcher::angle_steps(const GridView& grid, const Point2f* pts, std::size_t n,
                                    const SearchWindow& window, double& step) {
  double max_r = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    max_r =
        std::max(max_r, std::hypot(static_cast<double>(pts[i].x), static_cast<double>(pts[i].y)));
  }
  if (window.step_range > 0.0) max_r = std::min(max_r, window.step_range);
  step = angular_step(grid.resolution, max_r);
  int angles = static_cast<int>(std::ceil(window.angular / step));
  if (2 * angles + 1 > static_cast<int>(limits_.max_angles)) {
    ++truncated_;
    angles = static_cast<int>(limits_.max_angles / 2);
    step = window.angular / std::max(angles, 1);
  }
  return angles;
}

std::size_t CorrelativeMatcher::discretise(const GridView& grid, const Point2f* pts, std::size_t n,
                                           const core::Pose2& prior, int angles, double step) {
  const std::size_t stride =
      n > limits_.max_points ? (n + limits_.max_points - 1) / limits_.max_points : 1;
  const double inv = 1.0 / grid.resolution;
  std::size_t used = 0;
  for (std::size_t i = 0; i < n; i += stride) ++used;
  points_ = used;
  angle_count_ = 2 * angles + 1;
  angle_step_ = step;
  for (int k = 0; k < angle_count_; ++k) {
    const double yaw = prior.yaw + (k - angles) * step;
    const double c = std::cos(yaw), s = std::sin(yaw);
    std::int32_t* out = cells_ + static_cast<std::size_t>(k) * limits_.max_points * 2;
    std::size_t j = 0;
    for (std::size_t i = 0; i < n; i += stride, ++j) {
      const double wx = prior.x + c * pts[i].x - s * pts[i].y;
      const double wy = prior.y + s * pts[i].x + c * pts[i].y;
      out[2 * j] = static_cast<std::int32_t>(std::floor((wx - grid.origin_x) * inv));
      out[2 * j + 1] = static_cast<std::int32_t>(std::floor((wy - grid.origin_y) * inv));
    }
  }
  return used;
}

SearchResult CorrelativeMatcher::search_window(const GridView& grid, const Point2f* pts,
                                               std::size_t n, const core::Pose2& prior,
                                               const SearchWindow& window,
                                               double translation_penalty,
                                               double rotation_penalty) {
  SearchResult best{};
  if (n == 0 || grid.empty()) return best;
  double step = 0.0;
  const int angles = angle_steps(grid, pts, n, window, step);
  const std::size_t used = discretise(grid, pts, n, prior, angles, step);
  const int lin = static_cast<int>(std::ceil(window.linear / grid.resolution));
  classify(0, grid.width, grid.height, lin);
  const float inv_n = 1.0F / static_cast<float>(used);
  float best_value = -1.0F;
  float row[2 * kRowHalf + 1];
  for (int k = 0; k < angle_count_; ++k) {
    const double dyaw = (k - angles) * step;
    for (int oy = -lin; oy <= lin; ++oy) {
      if (lin == kRowHalf) sum_row(grid, k, oy, row);
      for (int ox = -lin; ox <= lin; ++ox) {
        const float sum = lin == kRowHalf
                              ? row[ox + lin]
                              : sum_shifted(grid.cells, grid.width, k, ox, oy, nullptr, 0, &grid);
        const double dx = ox * grid.resolution, dy = oy * grid.resolution;
        const float score = sum * inv_n;
        const auto value =
            static_cast<float>(score * std::exp(-(translation_penalty * (dx * dx + dy * dy) +
                                                  rotation_penalty * dyaw * dyaw)));
        if (value > best_value) {
          best_value = value;
          best.score = score;
          best.pose = {prior.x + dx, prior.y + dy, core::wrap_angle(prior.yaw + dyaw)};
          best.found = true;
        }
      }
    }
  }
  return best;
}

void CorrelativeMatcher::classify(int pad, int width, int height, int lin) {
  for (int k = 0; k < angle_count_; ++k) {
    std::int32_t* c = cells_ + static_cast<std::size_t>(k) * limits_.max_points * 2;
    std::int32_t* f = flat_ + static_cast<std::size_t>(k) * limits_.max_points;
    std::size_t inside = 0, edge = 0, off = 0;
    for (std::size_t j = 0; j < points_; ++j) {
      const int cx = c[2 * j], cy = c[2 * j + 1];
      const int x = cx + pad, y = cy + pad;
      if (x + lin < 0 || y + lin < 0 || x - lin >= width || y - lin >= height) {
        ++off;
      } else if (x - lin >= 0 && y - lin >= 0 && x + lin < width && y + lin < height) {
        f[inside++] = y * width + x;
      } else {  // compacted in place: edge <= j, and this point is read before it is written
        c[2 * edge] = cx;
        c[2 * edge + 1] = cy;
        ++edge;
      }
    }
    inside_[k] = static_cast<std::int32_t>(inside);
    edge_[k] = static_cast<std::int32_t>(edge);
    off_[k] = static_cast<std::int32_t>(off);
  }
}

float CorrelativeMatcher::sum_shifted(const std::uint8_t* cells, int width, int angle, int ox,
                                      int oy, const PrecomputedGrid* pre, int level,
                                      const GridView* grid) const {
  const float* prob = match_table().prob;
  const auto a = static_cast<std::size_t>(angle);
  const std::int32_t* f = flat_ + a * limits_.max_points;
  const std::int32_t shift = oy * width + ox;
  float sum = static_cast<float>(off_[a]) * prob[0];
  const auto inside = static_cast<std::size_t>(inside_[a]);
  const auto edge = static_cast<std::size_t>(edge_[a]);
  for (std::size_t j = 0; j < inside; ++j) sum += prob[cells[f[j] + shift]];
  const std::int32_t* c = cells_ + a * limits_.max_points * 2;
  for (std::size_t j = 0; j < edge; ++j) {
    const int x = c[2 * j] + ox, y = c[2 * j + 1] + oy;
    sum += prob[pre != nullptr ? pre->at(level, x, y) : grid->at(x, y)];
  }
  return sum;
}

void CorrelativeMatcher::sum_row(const GridView& grid, int angle, int oy, float* out) const {
  // Point by point, each adding to every shift of the row: the cells under a point are side
  // by side in memory, and the row's sums are independent chains of additions held in
  // registers (sum_shifted's one sum per call is a single chain, bound by the adder's
  // latency).
  constexpr int kN = 2 * kRowHalf + 1;
  const float* prob = match_table().prob;
  const auto a = static_cast<std::size_t>(angle);
  float acc[kN];
  const float start = static_cast<float>(off_[a]) * prob[0];
  for (float& v : acc) v = start;
  const std::int32_t* f = flat_ + a * limits_.max_points;
  const auto inside = static_cast<std::size_t>(inside_[a]);
  const std::int32_t shift = oy * grid.width - kRowHalf;
  for (std::size_t j = 0; j < inside; ++j) {
    const std::uint8_t* cells = grid.cells + (f[j] + shift);
    for (int x = 0; x < kN; ++x) acc[x] += prob[cells[x]];
  }
  const std::int32_t* c = cells_ + a * limits_.max_points * 2;
  const auto edge = static_cast<std::size_t>(edge_[a]);
  for (std::size_t j = 0; j < edge; ++j) {
    const int y = c[2 * j + 1] + oy;
    for (int x = 0; x < kN; ++x) acc[x] += prob[grid.at(c[2 * j] + x - kRowHalf, y)];
  }
  for (int x = 0; x < kN; ++x) out[x] = acc[x];
}

void CorrelativeMatcher::sum_quad(const PrecomputedGrid& pre, int level, int angle, int ox, int oy,
                                  int half, float* out) const {
  // The four children of a branch-and-bound node in one pass over the points: four
  // independent sums (each in sum_shifted's order), and a point's four cells two rows apart.
  const float* prob = match_table().prob;
  const std::uint8_t* cells = pre.level(level);
  const int width = pre.padded_width();
  const auto a = static_cast<std::size_t>(angle);
  const std::int32_t* f = flat_ + a * limits_.max_points;
  const auto inside = static_cast<std::size_t>(inside_[a]);
  const auto edge = static_cast<std::size_t>(edge_[a]);
  float s0 = static_cast<float>(off_[a]) * prob[0];
  float s1 = s0, s2 = s0, s3 = s0;
  const std::int32_t shift = oy * width + ox;
  const std::ptrdiff_t dx = half, dy = static_cast<std::ptrdiff_t>(half) * width;
  for (std::size_t j = 0; j < inside; ++j) {
    const std::uint8_t* p = cells + (f[j] + shift);
    s0 += prob[p[0]];
    s1 += prob[p[dx]];
    s2 += prob[p[dy]];
    s3 += prob[p[dy + dx]];
  }
  const std::int32_t* c = cells_ + a * limits_.max_points * 2;
  for (std::size_t j = 0; j < edge; ++j) {
    const int x = c[2 * j] + ox, y = c[2 * j + 1] + oy;
    s0 += prob[pre.at(level, x, y)];
    s1 += prob[pre.at(level, x + half, y)];
    s2 += prob[pre.at(level, x, y + half)];
    s3 += prob[pre.at(level, x + half, y + half)];
  }
  out[0] = s0;
  out[1] = s1;
  out[2] = s2;
  out[3] = s3;
}

float CorrelativeMatcher::score_level(const PrecomputedGrid& pre, int level,
                                      const Candidate& cand) const {
  return sum_shifted(pre.level(level), pre.padded_width(), cand.angle, cand.ox, cand.oy, &pre,
                     level, nullptr) /
         static_cast<float>(points_);
}

void CorrelativeMatcher::branch(const PrecomputedGrid& pre, const Candidate& c, int level, int lin,
                                float& best, Candidate& best_c) const {
  if (level == 0) {
    if (c.score > best) {
      best = c.score;
      best_c = c;
    }
    return;
  }
  const int half = 1 << (level - 1);
  Candidate kids[4];
  int count = 0;
  if (c.ox + half <= lin && c.oy + half <= lin) {
    float sums[4];
    sum_quad(pre, level - 1, c.angle, c.ox, c.oy, half, sums);
    for (int q = 0; q < 4; ++q) {
      kids[count++] = Candidate{sums[q] / static_cast<float>(points_), c.angle,
                                c.ox + (q & 1) * half, c.oy + (q >> 1) * half};
    }
  } else {
    for (int dy = 0; dy < 2; ++dy) {
      for (int dx = 0; dx < 2; ++dx) {
        Candidate k{0.0F, c.angle, c.ox + dx * half, c.oy + dy * half};
        if (k.ox > lin || k.oy > lin) continue;
        k.score = score_level(pre, level - 1, k);
        kids[count++] = k;
      }
    }
  }
  for (int i = 1; i < count; ++i) {  // four at most: insertion sort, best first
    for (int j = i; j > 0 && kids[j].score > kids[j - 1].score; --j)
      std::swap(kids[j], kids[j - 1]);
  }
  for (int i = 0; i < count; ++i) {
    if (kids[i].score <= best) break;
    branch(pre, kids[i], level - 1, lin, best, best_c);
  }
}

SearchResult CorrelativeMatcher::search_bnb(const PrecomputedGrid& pre, const Point2f* pts,
                                            std::size_t n, const core::Pose2& prior,
                                            const SearchWindow& window, float min_score) {
  SearchResult out{};
  const GridView& grid = pre.grid();
  if (n == 0 || grid.empty()) return out;
  double step = 0.0;
  const int angles = angle_steps(grid, pts, n, window, step);
  discretise(grid, pts, n, prior, angles, step);
  const int lin = static_cast<int>(std::ceil(window.linear / grid.resolution));
  classify(pre.pad(), pre.padded_width(), pre.padded_height(), lin);
  const int top = pre.depth() - 1;
  const int w = 1 << top;
  std::size_t count = 0;
  for (int k = 0; k < angle_count_; ++k) {
    for (int oy = -lin; oy <= lin; oy += w) {
      for (int ox = -lin; ox <= lin; ox += w) {
        if (count == limits_.max_candidates) {
          ++truncated_;
          goto scored;
        }
        Candidate c{0.0F, k, ox, oy};
        c.score = score_level(pre, top, c);
        candidates_[count++] = c;
      }
    }
  }
scored:
  std::sort(candidates_, candidates_ + count,
            [](const Candidate& a, const Candidate& b) { return a.score > b.score; });
  float best = min_score;
  Candidate best_c{-1.0F, 0, 0, 0};
  for (std::size_t i = 0; i < count; ++i) {
    if (candidates_[i].score <= best) break;
    branch(pre, candidates_[i], top, lin, best, best_c);
  }
  if (best_c.score < 0.0F) return out;
  out.found = true;
  out.score = best_c.score;
  out.pose = {prior.x + best_c.ox * grid.resolution, prior.y + best_c.oy * grid.resolution,
              core::wrap_angle(prior.yaw + (best_c.angle - angles) * step)};
  return out;
}

TrackResult track_scan(CorrelativeMatcher& matcher, const GridView& grid, const Point2f* pts,
                       std::size_t n, const core::Pose2& prior, const TrackOptions& o) {
  core::Pose2 seed = prior;
  float seed_score = 0.0F;
  if (o.search) {
    const SearchResult sr = matcher.search_window(grid, pts, n, prior, o.window,
                                                  o.translation_penalty, o.rotation_penalty);
    if (sr.found) {
      seed = sr.pose;
      seed_score = sr.score;
    }
  }
  TrackResult out;
  RefineResult rr = refine_pose(grid, pts, n, prior, seed, o.weights);
  out.score = match_score(grid, pts, n, rr.pose);
  if (o.search && out.score + o.disagreement < seed_score) {
    out.disagreed = true;
    rr = refine_pose(grid, pts, n, seed, seed, o.weights);
    out.score = match_score(grid, pts, n, rr.pose);
  }
  out.pose = rr.pose;
  return out;
}

}  // namespace strider::perception
