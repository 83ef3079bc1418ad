#include "strider/perception/stair_vision.hpp"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>

namespace strider::perception {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kPyramidLevels = 6;  // windows of 1, 2, 4, ... 32 px

// std::lround of a float (halves away from zero), without the library call: the float's
// value plus a half is exact in double, and truncation then rounds the same way. The Hough
// votes call it for every edge pixel and angle.
inline int round_half_away(float v) {
  const double d = static_cast<double>(v);
  return static_cast<int>(d >= 0.0 ? d + 0.5 : d - 0.5);
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

template <class T>
bool take(core::Arena& arena, core::FixedVector<T>& v, std::size_t n, std::size_t& bytes,
          bool sized) {
  bytes += n * sizeof(T);
  return v.init(arena, n) && (!sized || v.resize(n));
}

}  // namespace

bool StairVision::init(core::Arena& arena, const hal::CameraIntrinsics& k,
                       const StairVisionParams& p) {
  k_ = k;
  p_ = p;
  w_ = k.width;
  h_ = k.height;
  if (w_ < 8 || h_ < 8 || p.dilate_width == 0 || p.dilate_height == 0 || p.dilate_width > 63 ||
      p.dilate_height > 63 || p.hough_rho <= 0.0 || p.hough_theta_deg <= 0.0 || p.max_lines == 0 ||
      p.min_group_lines == 0 ||
      (p.depth_edges && (p.depth_smooth_px % 2 == 0 || p.depth_smooth_px > 63))) {
    return false;
  }
  const std::size_t px = static_cast<std::size_t>(w_) * h_;
  bytes_ = 0;

  // The elliptical kernel, row by row, as OpenCV's getStructuringElement(MORPH_ELLIPSE) draws
  // it, so the dilation matches cv::dilate pixel for pixel.
  const int kw = static_cast<int>(p.dilate_width), kh = static_cast<int>(p.dilate_height);
  const int r = kh / 2, c = kw / 2;
  const double inv_r2 = r != 0 ? 1.0 / (static_cast<double>(r) * r) : 0.0;
  if (!take(arena, row_span_, static_cast<std::size_t>(kh), bytes_, true) ||
      !take(arena, span_index_, static_cast<std::size_t>(kh), bytes_, true) ||
      !take(arena, spans_, static_cast<std::size_t>(kh), bytes_, false)) {
    return false;
  }
  for (int i = 0; i < kh; ++i) {
    const int dy = i - r;
    int j1 = 0, j2 = 0;
    if (std::abs(dy) <= r) {
      const auto dx = static_cast<int>(
          std::lround(c * std::sqrt(static_cast<double>(r * r - dy * dy) * inv_r2)));
      j1 = std::max(c - dx, 0);
      j2 = std::min(c + dx + 1, kw);
    }
    Span s{j1 - c, j2 - 1 - c};
    row_span_[static_cast<std::size_t>(i)] = s;
    std::size_t idx = spans_.size();
    for (std::size_t q = 0; q < spans_.size(); ++q) {
      if (spans_[q].a == s.a && spans_[q].b == s.b) idx = q;
    }
    if (idx == spans_.size() && s.b >= s.a && !spans_.push_back(s)) return false;
    span_index_[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(idx);
  }
  pad_ = std::max(kw, 32);
  pad_w_ = w_ + 2 * static_cast<std::size_t>(pad_);
  const std::size_t pw = static_cast<std::size_t>(w_) + 2, ph = static_cast<std::size_t>(h_) + 2;
  if (!take(arena, gray_, px, bytes_, true) || !take(arena, dilated_, px, bytes_, true) ||
      !take(arena, edges_, px, bytes_, true) ||
      !take(arena, hmax_, spans_.size() * px, bytes_, true) ||
      !take(arena, pyramid_, kPyramidLevels * pad_w_, bytes_, true) ||
      !take(arena, padded_, pw * ph, bytes_, true) || !take(arena, dx_, px, bytes_, true) ||
      !take(arena, dy_, px, bytes_, true) || !take(arena, mag_, pw * ph, bytes_, true) ||
      !take(arena, stack_, px, bytes_, false) || !take(arena, points_, px, bytes_, false) ||
      !take(arena, mask_, px, bytes_, true)) {
    return false;
  }

  // Hough: angles 0 .. pi in theta steps, rho over the image diagonal both ways.
  const double theta = p.hough_theta_deg * kPi / 180.0;
  num_angle_ = static_cast<std::uint32_t>(std::lround(kPi / theta));
  num_rho_ = static_cast<std::uint32_t>(std::lround(((w_ + h_) * 2.0 + 1.0) / p.hough_rho));
  if (num_angle_ == 0 ||
      !take(arena, accum_, static_cast<std::size_t>(num_angle_) * num_rho_, bytes_, true) ||
      !take(arena, trig_, 2 * static_cast<std::size_t>(num_angle_), bytes_, true)) {
    return false;
  }
  for (std::size_t n = 0; n < num_angle_; ++n) {
    trig_[2 * n] = static_cast<float>(std::cos(n * theta) / p.hough_rho);
    trig_[2 * n + 1] = static_cast<float>(std::sin(n * theta) / p.hough_rho);
  }
  if (p.depth_edges && (!take(arena, depth_smooth_, px, bytes_, true) ||
                        !take(arena, depth_step_, px, bytes_, true) ||
                        !take(arena, depth_edges_, px, bytes_, true) ||
                        !take(arena, depth_hough_, p.max_lines, bytes_, false))) {
    return false;
  }
  // The image's lines, then the depth's that no image line covers.
  const std::size_t ml = static_cast<std::size_t>(p.max_lines) * (p.depth_edges ? 2 : 1);
  const std::size_t mg = ml / p.min_group_lines + 1;
  return take(arena, hough_, ml, bytes_, false) && take(arena, kept_, ml, bytes_, false) &&
         take(arena, grouped_, ml, bytes_, false) && take(arena, order_, ml, bytes_, false) &&
         take(arena, path_, 2 * (static_cast<std::size_t>(w_) + h_), bytes_, false) &&
         take(arena, used_, ml, bytes_, true) && take(arena, groups_, mg, bytes_, false) &&
         take(arena, features_, mg, bytes_, true);
}

void StairVision::process(const hal::RgbdFrame& frame, const CameraTilt& tilt,
                          StairVisionTimes* times) {
  // Each stage, timed only when the caller asks (the benchmark's breakdown).
  auto stage = [times](double StairVisionTimes::*slot, auto&& run) {
    if (times == nullptr) {
      run();
      return;
    }
    const auto t = std::chrono::steady_clock::now();
    run();
    times->*slot = ms_since(t);
  };
  stage(&StairVisionTimes::gray_ms, [&] { to_gray(frame.color.data()); });
  stage(&StairVisionTimes::dilate_ms, [&] { dilate(); });
  stage(&StairVisionTimes::canny_ms, [&] { canny(); });
  if (p_.depth_edges) {
    stage(&StairVisionTimes::depth_edges_ms, [&] { find_depth_edges(frame.depth.data()); });
  }
  stage(&StairVisionTimes::hough_ms, [&] { hough(); });
  stage(&StairVisionTimes::group_ms, [&] { group(frame.depth.data(), tilt); });
}

void StairVision::to_gray(const std::uint8_t* bgr) {
  // ITU-R BT.601 luma in 8.8 fixed point (OpenCV's weights, rounded).
  std::uint8_t* __restrict out = gray_.data();
  const std::size_t px = static_cast<std::size_t>(w_) * h_;
  for (std::size_t i = 0; i < px; ++i) {
    const std::uint32_t b = bgr[3 * i], g = bgr[3 * i + 1], r = bgr[3 * i + 2];
    out[i] = static_cast<std::uint8_t>((b * 29U + g * 150U + r * 77U + 128U) >> 8);
  }
}

void StairVision::dilate() {
  // Grey-level dilation = the maximum over the kernel. Each kernel row is a horizontal span,
  // so the maximum over a span is taken once per image row (from maxima over power-of-two
  // windows: two lookups whatever the span), and the rows of the kernel then combine
  // vertically. Outside the image counts as 0, the identity of max on uint8, which is what
  // OpenCV's default border for dilation means.
  const std::size_t w = w_, h = h_;
  const std::size_t pw = pad_w_;
  const auto pad = static_cast<std::size_t>(pad_);
  std::uint8_t* lv = pyramid_.data();
  for (std::size_t y = 0; y < h; ++y) {
    std::uint8_t* __restrict l0 = lv;
    std::memset(l0, 0, pw);
    std::memcpy(l0 + pad, gray_.data() + y * w, w);
    for (int level = 1; level < kPyramidLevels; ++level) {
      const std::size_t step = std::size_t{1} << (level - 1);
      const std::uint8_t* __restrict prev = lv + static_cast<std::size_t>(level - 1) * pw;
      std::uint8_t* __restrict cur = lv + static_cast<std::size_t>(level) * pw;
      for (std::size_t x = 0; x + step < pw; ++x) cur[x] = std::max(prev[x], prev[x + step]);
      for (std::size_t x = pw - step; x < pw; ++x) cur[x] = prev[x];
    }
    for (std::size_t s = 0; s < spans_.size(); ++s) {
      const int len = spans_[s].b - spans_[s].a + 1;
      int level = 0;
      while ((2 << level) <= len) ++level;
      const int win = 1 << level;
      const std::uint8_t* __restrict m = lv + static_cast<std::size_t>(level) * pw;
      const std::uint8_t* __restrict m0 = m + pad + spans_[s].a;
      const std::uint8_t* __restrict m1 = m + pad + spans_[s].b - win + 1;
      std::uint8_t* __restrict out = hmax_.data() + (s * h + y) * w;
      for (std::size_t x = 0; x < w; ++x) out[x] = std::max(m0[x], m1[x]);
    }
  }
  const int r = static_cast<int>(p_.dilate_height) / 2;
  for (std::size_t y = 0; y < h; ++y) {
    std::uint8_t* __restrict out = dilated_.data() + y * w;
    std::memset(out, 0, w);
    for (std::size_t i = 0; i < row_span_.size(); ++i) {
      if (row_span_[i].b < row_span_[i].a) continue;
      const long yy = static_cast<long>(y) + static_cast<long>(i) - r;
      if (yy < 0 || yy >= static_cast<long>(h)) continue;
      const std::uint8_t* __restrict in =
          hmax_.data() + (span_index_[i] * h + static_cast<std::size_t>(yy)) * w;
      for (std::size_t x = 0; x < w; ++x) out[x] = std::max(out[x], in[x]);
    }
  }
}

namespace {

// One row of the 3 x 3 Sobel pair and its L1 magnitude from the padded rows above (a), at (b)
// and below (c). GCC takes __restrict from parameters, not from locals: with these it
// vectorises the row (with locals it gave up on more than ten run-time alias checks).
void sobel_row(const std::uint8_t* __restrict a, const std::uint8_t* __restrict b,
               const std::uint8_t* __restrict c, std::int16_t* __restrict gx,
               std::int16_t* __restrict gy, std::int16_t* __restrict m, std::size_t w) {
  for (std::size_t x = 0; x < w; ++x) {
    const int sx = (a[x + 2] + 2 * b[x + 2] + c[x + 2]) - (a[x] + 2 * b[x] + c[x]);
    const int sy = (c[x] + 2 * c[x + 1] + c[x + 2]) - (a[x] + 2 * a[x + 1] + a[x + 2]);
    gx[x] = static_cast<std::int16_t>(sx);
    gy[x] = static_cast<std::int16_t>(sy);
    m[x] = static_cast<std::int16_t>(std::abs(sx) + std::abs(sy));
  }
}

}  // namespace

void StairVision::canny() {
  // Sobel 3 x 3 on a replicated border, L1 magnitude, non-maximum suppression along the
  // gradient's sector (the tan 22.5° test in 15-bit fixed point) and hysteresis from the
  // strong pixels through 8-connected weak ones: the classic detector with OpenCV's rules,
  // so its thresholds mean the same.
  const std::size_t w = w_, h = h_, pw = w + 2;
  std::uint8_t* pd = padded_.data();
  for (std::size_t y = 0; y < h; ++y) {
    std::uint8_t* row = pd + (y + 1) * pw;
    std::memcpy(row + 1, dilated_.data() + y * w, w);
    row[0] = row[1];
    row[w + 1] = row[w];
  }
  std::memcpy(pd, pd + pw, pw);
  std::memcpy(pd + (h + 1) * pw, pd + h * pw, pw);

  std::int16_t* mag = mag_.data();
  std::memset(mag, 0, mag_.size() * sizeof(std::int16_t));
  for (std::size_t y = 0; y < h; ++y) {
    const std::uint8_t* a = pd + y * pw;
    sobel_row(a, a + pw, a + 2 * pw, dx_.data() + y * w, dy_.data() + y * w, mag + (y + 1) * pw + 1,
              w);
  }

  constexpr int kShift = 15;
  constexpr int kTg22 = 13573;  // tan(22.5°) * 2^15
  const int low = static_cast<int>(std::min(p_.canny_low, p_.canny_high));
  const int high = static_cast<int>(std::max(p_.canny_low, p_.canny_high));
  std::uint8_t* map = edges_.data();  // 0 none, 1 weak, 2 strong; then 255 / 0
  stack_.clear();
  const auto step = static_cast<std::ptrdiff_t>(pw);
  for (std::size_t y = 0; y < h; ++y) {
    const std::int16_t* gx = dx_.data() + y * w;
    const std::int16_t* gy = dy_.data() + y * w;
    const std::int16_t* m = mag + (y + 1) * pw + 1;
    std::uint8_t* out = map + y * w;
    for (std::size_t x = 0; x < w; ++x) {
      const int mv = m[x];
      out[x] = 0;
      if (mv <= low) continue;
      const int xs = std::abs(gx[x]);
      const int ys = std::abs(gy[x]) << kShift;
      const int tg22x = xs * kTg22;
      const auto xi = static_cast<std::ptrdiff_t>(x);
      bool peak = false;
      if (ys < tg22x) {
        peak = mv > m[xi - 1] && mv >= m[xi + 1];
      } else {
        const int tg67x = tg22x + (xs << (kShift + 1));
        if (ys > tg67x) {
          peak = mv > m[xi - step] && mv >= m[xi + step];
        } else {
          const std::ptrdiff_t s = (gx[x] ^ gy[x]) < 0 ? -1 : 1;
          peak = mv > m[xi - step - s] && mv > m[xi + step + s];
        }
      }
      if (!peak) continue;
      if (mv > high) {
        out[x] = 2;
        (void)stack_.push_back(static_cast<std::uint32_t>(y * w + x));
      } else {
        out[x] = 1;
      }
    }
  }
  while (!stack_.empty()) {
    const std::uint32_t i = stack_.back();
    stack_.pop_back();
    const std::uint32_t y = i / w_, x = i % w_;
    for (int oy = -1; oy <= 1; ++oy) {
      const std::int64_t ny = static_cast<std::int64_t>(y) + oy;
      if (ny < 0 || ny >= static_cast<std::int64_t>(h)) continue;
      for (int ox = -1; ox <= 1; ++ox) {
        const std::int64_t nx = static_cast<std::int64_t>(x) + ox;
        if (nx < 0 || nx >= static_cast<std::int64_t>(w)) continue;
        const auto j = static_cast<std::size_t>(ny) * w + static_cast<std::size_t>(nx);
        if (map[j] == 1) {
          map[j] = 2;
          (void)stack_.push_back(static_cast<std::uint32_t>(j));
        }
      }
    }
  }
  const std::size_t px = w * h;
  for (std::size_t i = 0; i < px; ++i) map[i] = map[i] == 2 ? 255 : 0;
}

void StairVision::find_depth_edges(const std::uint16_t* depth) {
  // Each row's depth is averaged over a window of columns (valid pixels only; a window with
  // fewer than half valid has none), which cuts the noise along the mostly horizontal edges
  // looked for without blurring them. d(y) = s(y+1) - s(y-1) is the step across row y; an
  // occlusion is a step far larger than the surface's own slope just above and below it
  // (d(y-2), d(y+2)), where a floor seen at a grazing angle changes as fast everywhere. The
  // edge is the row of the largest step.
  const std::size_t w = w_, h = h_;
  const auto r = static_cast<std::size_t>(p_.depth_smooth_px / 2);
  const std::size_t win = 2 * r + 1;
  // 1 / count in 16.16 fixed point: a multiply per pixel instead of a division.
  std::uint64_t inv[64] = {};
  for (std::size_t c = 1; c <= win; ++c) inv[c] = ((std::uint64_t{1} << 16) + c / 2) / c;
  for (std::size_t y = 0; y < h; ++y) {
    const std::uint16_t* __restrict in = depth + y * w;
    std::uint16_t* __restrict out = depth_smooth_.data() + y * w;
    std::uint64_t sum = 0;
    std::size_t count = 0;
    for (std::size_t x = 0; x < std::min(r, w); ++x) {
      sum += in[x];
      count += in[x] != 0 ? 1 : 0;
    }
    for (std::size_t x = 0; x < w; ++x) {
      if (x + r < w) {
        sum += in[x + r];
        count += in[x + r] != 0 ? 1 : 0;
      }
      if (x >= r + 1) {
        sum -= in[x - r - 1];
        count -= in[x - r - 1] != 0 ? 1 : 0;
      }
      out[x] = 2 * count > win ? static_cast<std::uint16_t>(std::min<std::uint64_t>(
                                     (sum * inv[count] + (1U << 15)) >> 16, 65535))
                               : 0;
    }
  }
  // d(y) once per pixel, then the test per pixel: most fail the first comparison.
  std::int32_t* st = depth_step_.data();
  const std::uint16_t* sm = depth_smooth_.data();
  std::memset(st, 0, depth_step_.size() * sizeof(std::int32_t));
  for (std::size_t y = 1; y + 1 < h; ++y) {
    const std::uint16_t* __restrict above = sm + (y - 1) * w;
    const std::uint16_t* __restrict below = sm + (y + 1) * w;
    std::int32_t* __restrict out = st + y * w;
    for (std::size_t x = 0; x < w; ++x) {
      const std::int32_t a = above[x], b = below[x];
      out[x] = a != 0 && b != 0 ? b - a : 0;
    }
  }
  const auto scale = static_cast<float>(k_.depth_scale);
  const auto base = static_cast<float>(p_.depth_jump_m) / scale;
  const auto base_units = static_cast<std::int32_t>(std::min(base, 1e9F));  // d <= base: no edge
  const float per = static_cast<float>(p_.depth_jump_per_m2) * scale;
  std::uint8_t* e = depth_edges_.data();
  std::memset(e, 0, depth_edges_.size());
  for (std::size_t y = 3; y + 3 < h; ++y) {
    const std::int32_t* row = st + y * w;
    const std::int32_t *up1 = row - w, *up2 = row - 2 * w, *dn1 = row + w, *dn2 = row + 2 * w;
    for (std::size_t x = 0; x < w; ++x) {
      const std::int32_t d = std::abs(row[x]);
      if (d <= base_units) continue;
      // The row of the largest step: none as large just above, none larger just below.
      if (d <= std::abs(up1[x]) || d < std::abs(dn1[x])) continue;
      const auto z = static_cast<float>(std::min(sm[(y - 1) * w + x], sm[(y + 1) * w + x]));
      if (static_cast<float>(d) <= base + per * z * z) continue;
      if (d > 3 * std::max(std::abs(up2[x]), std::abs(dn2[x]))) e[y * w + x] = 255;
    }
  }
}

void StairVision::hough() {
  hough_on(edges_.data(), hough_);
  if (p_.depth_edges) hough_on(depth_edges_.data(), depth_hough_);
}

void StairVision::hough_on(const std::uint8_t* e, core::FixedVector<ImageLine>& out) {
  // The progressive probabilistic Hough transform (Matas, Galambos, Kittler): edge points in
  // random order vote; when a cell reaches the threshold, the segment through the point is
  // followed along the line with at most max_line_gap missing pixels, its points leave the
  // image and (when it is long enough) take back their votes, and the segment is output.
  const int w = static_cast<int>(w_), h = static_cast<int>(h_);
  out.clear();
  points_.clear();
  std::memset(accum_.data(), 0, accum_.size() * sizeof(std::int32_t));
  std::uint8_t* mask = mask_.data();
  const std::size_t px = static_cast<std::size_t>(w_) * h_;
  // The mask in a loop of its own (it vectorises); the edge points, in order, from it eight
  // pixels at a time: an edge map is mostly empty, and a test per pixel mispredicts on the
  // rest.
  for (std::size_t i = 0; i < px; ++i) mask[i] = e[i] != 0 ? 1 : 0;
  static_assert(std::endian::native == std::endian::little, "the lowest byte first");
  std::size_t i = 0;
  for (; i + 8 <= px; i += 8) {
    std::uint64_t word = 0;
    std::memcpy(&word, mask + i, sizeof word);
    while (word != 0) {
      const auto b = static_cast<std::size_t>(std::countr_zero(word)) / 8;
      (void)points_.push_back(static_cast<std::uint32_t>(i + b));
      word &= word - 1;  // the byte's one set bit (a mask byte is 0 or 1)
    }
  }
  for (; i < px; ++i) {
    if (mask[i] != 0) (void)points_.push_back(static_cast<std::uint32_t>(i));
  }
  rng_.reseed(p_.seed);
  const int half_rho = static_cast<int>(num_rho_ - 1) / 2;
  const float* trig = trig_.data();
  std::int32_t* acc = accum_.data();
  const int nrho = static_cast<int>(num_rho_);
  const int threshold = static_cast<int>(p_.hough_threshold);
  const int line_len = static_cast<int>(p_.min_line_length);
  const int line_gap = static_cast<int>(p_.max_line_gap);
  const double theta = p_.hough_theta_deg * kPi / 180.0;
  const bool track = p_.hough_track_edges;
  const double tan_half = std::tan(0.5 * theta);
  constexpr int kShift = 16;

  for (std::size_t count = points_.size(); count > 0; --count) {
    const std::size_t idx = static_cast<std::size_t>(rng_.next() % count);
    const std::uint32_t pt = points_[idx];
    points_[idx] = points_[count - 1];
    const int x = static_cast<int>(pt % w_), y = static_cast<int>(pt / w_);
    if (mask[pt] == 0) continue;  // taken by an earlier segment
    int best = threshold - 1, best_n = 0;
    for (std::size_t n = 0; n < num_angle_; ++n) {
      const int rr = round_half_away(static_cast<float>(x) * trig[2 * n] +
                                     static_cast<float>(y) * trig[2 * n + 1]) +
                     half_rho;
      const int v = ++acc[static_cast<std::ptrdiff_t>(n) * nrho + rr];
      if (v > best) {
        best = v;
        best_n = static_cast<int>(n);
      }
    }
    if (best < threshold) continue;

    // Walk the line through (x, y) in fixed point along its major axis, both ways, allowing
    // max_line_gap missing pixels. With edge tracking the walk may step one pixel across the
    // line onto an edge pixel, as long as its total drift stays within the angle bin's width
    // (so a line between two of the 3° bins is followed to its ends instead of being lost
    // after a few dozen pixels, which is what the plain walk does).
    const double a = -std::sin(best_n * theta), b = std::cos(best_n * theta);
    int x0 = x, y0 = y, dx0 = 0, dy0 = 0;
    const bool xflag = std::fabs(a) > std::fabs(b);
    if (xflag) {
      dx0 = a > 0 ? 1 : -1;
      dy0 = static_cast<int>(std::lround(b * (1 << kShift) / std::fabs(a)));
      y0 = (y0 << kShift) + (1 << (kShift - 1));
    } else {
      dy0 = b > 0 ? 1 : -1;
      dx0 = static_cast<int>(std::lround(a * (1 << kShift) / std::fabs(b)));
      x0 = (x0 << kShift) + (1 << (kShift - 1));
    }
    int end_x[2] = {x, x}, end_y[2] = {y, y};
    path_.clear();
    for (int k = 0; k < 2; ++k) {
      int gap = 0, cx = x0, cy = y0, drift = 0, steps = 0;
      const int sx = k == 0 ? dx0 : -dx0, sy = k == 0 ? dy0 : -dy0;
      for (;; cx += sx, cy += sy, ++steps) {
        int j1 = xflag ? cx : (cx >> kShift) + drift;
        int i1 = xflag ? (cy >> kShift) + drift : cy;
        if (j1 < 0 || j1 >= w || i1 < 0 || i1 >= h) break;
        bool found = mask[static_cast<std::size_t>(i1) * w_ + static_cast<std::size_t>(j1)] != 0;
        if (!found && track) {
          const double allowed = 1.0 + steps * tan_half;
          for (const int o : {-1, 1}) {
            if (std::abs(drift + o) > allowed) continue;
            const int jj = xflag ? j1 : j1 + o, ii = xflag ? i1 + o : i1;
            if (jj < 0 || jj >= w || ii < 0 || ii >= h) continue;
            if (mask[static_cast<std::size_t>(ii) * w_ + static_cast<std::size_t>(jj)] != 0) {
              drift += o;
              j1 = jj;
              i1 = ii;
              found = true;
              break;
            }
          }
        }
        if (found) {
          gap = 0;
          end_x[k] = j1;
          end_y[k] = i1;
          (void)path_.push_back(static_cast<std::uint32_t>(i1) * w_ +
                                static_cast<std::uint32_t>(j1));
        } else if (++gap > line_gap) {
          break;
        }
      }
    }
    const bool good =
        std::abs(end_x[1] - end_x[0]) >= line_len || std::abs(end_y[1] - end_y[0]) >= line_len;
    // The segment's pixels leave the image (and, for a kept segment, take back their votes).
    for (const std::uint32_t q : path_) {
      if (mask[q] == 0) continue;  // the seed is on both halves of the walk
      mask[q] = 0;
      if (!good) continue;
      const int j1 = static_cast<int>(q % w_), i1 = static_cast<int>(q / w_);
      for (std::size_t n = 0; n < num_angle_; ++n) {
        const int rr = round_half_away(static_cast<float>(j1) * trig[2 * n] +
                                       static_cast<float>(i1) * trig[2 * n + 1]) +
                       half_rho;
        --acc[static_cast<std::ptrdiff_t>(n) * nrho + rr];
      }
    }
    if (!good) continue;
    ImageLine l;
    l.x0 = static_cast<float>(end_x[0]);
    l.y0 = static_cast<float>(end_y[0]);
    l.x1 = static_cast<float>(end_x[1]);
    l.y1 = static_cast<float>(end_y[1]);
    if (!out.push_back(l) || out.size() >= p_.max_lines) break;
  }
}

float StairVision::depth_at(const std::uint16_t* depth, float x, float y) const {
  const long cx = std::lround(x), cy = std::lround(y);
  const auto w = static_cast<long>(w_), h = static_cast<long>(h_);
  long best_d2 = 1L << 30;
  std::uint16_t best = 0;
  for (long oy = -2; oy <= 2; ++oy) {
    for (long ox = -2; ox <= 2; ++ox) {
      const long px = cx + ox, py = cy + oy;
      if (px < 0 || py < 0 || px >= w || py >= h) continue;
      const std::uint16_t d = depth[py * w + px];
      const long d2 = ox * ox + oy * oy;
      if (d != 0 && d2 < best_d2) {
        best_d2 = d2;
        best = d;
      }
    }
  }
  return static_cast<float>(best) * k_.depth_scale;
}

float StairVision::edge_depth_at(const std::uint16_t* depth, float x, float y) const {
  if (p_.edge_depth_px == 0) return depth_at(depth, x, y);
  const long cx = std::lround(x), cy = std::lround(y);
  const long r = p_.edge_depth_px;
  const auto w = static_cast<long>(w_), h = static_cast<long>(h_);
  std::uint16_t best = 0;
  for (long py = std::max(cy - r, 0L); py <= std::min(cy + r, h - 1); ++py) {
    for (long px = std::max(cx - 1, 0L); px <= std::min(cx + 1, w - 1); ++px) {
      const std::uint16_t d = depth[py * w + px];
      if (d != 0 && (best == 0 || d < best)) best = d;
    }
  }
  return static_cast<float>(best) * k_.depth_scale;
}

void StairVision::group(const std::uint16_t* depth, const CameraTilt& tilt) {
  // Complete the Hough segments: orientation, midpoint, length.
  auto complete = [](core::FixedVector<ImageLine>& lines) {
    for (ImageLine& l : lines) {
      if (l.x1 < l.x0) {
        std::swap(l.x0, l.x1);
        std::swap(l.y0, l.y1);
      }
      const float dx = l.x1 - l.x0, dy = l.y1 - l.y0;
      l.mx = 0.5F * (l.x0 + l.x1);
      l.my = 0.5F * (l.y0 + l.y1);
      l.length = std::sqrt(dx * dx + dy * dy);
      l.angle_deg = static_cast<float>(std::atan2(dy, dx) * 180.0 / kPi);
      if (l.angle_deg <= -90.0F) l.angle_deg += 180.0F;
    }
  };
  complete(hough_);
  if (p_.depth_edges) {
    // A depth line joins unless an image line runs alongside it: parallel within an angle
    // bin, overlapping it horizontally, its midpoint within depth_merge_px of the image line
    // (the dilation moves image edges a few pixels off the true boundary, so one nosing
    // would otherwise count as two stair edges).
    complete(depth_hough_);
    const std::size_t image_lines = hough_.size();
    const auto tol = static_cast<float>(p_.hough_theta_deg);
    const auto merge = static_cast<float>(p_.depth_merge_px);
    for (const ImageLine& d : depth_hough_) {
      bool covered = false;
      for (std::size_t i = 0; i < image_lines && !covered; ++i) {
        const ImageLine& l = hough_[i];
        if (std::fabs(l.angle_deg - d.angle_deg) >= tol || l.x1 < d.x0 || l.x0 > d.x1) continue;
        const float dist =
            std::fabs((d.mx - l.x0) * (l.y1 - l.y0) - (d.my - l.y0) * (l.x1 - l.x0)) / l.length;
        covered = dist <= merge;
      }
      if (!covered && !hough_.push_back(d)) break;
    }
  }
  group_lines_from(hough_.data(), hough_.size(), depth, tilt);
}

void StairVision::group_lines_from(const ImageLine* lines, std::size_t n,
                                   const std::uint16_t* depth, const CameraTilt& tilt) {
  // Steep and short lines go; of near-duplicates (midpoints within duplicate_px) the longer
  // stays, so the candidates are taken longest first.
  kept_.clear();
  order_.clear();
  for (std::size_t i = 0; i < n && order_.size() < order_.capacity(); ++i) {
    if (std::fabs(lines[i].angle_deg) >= p_.max_line_angle_deg) continue;
    if (lines[i].length < static_cast<float>(p_.min_line_length)) continue;
    (void)order_.push_back(static_cast<std::uint32_t>(i));
  }
  std::sort(order_.begin(), order_.end(), [&](std::uint32_t a, std::uint32_t b) {
    return lines[a].length != lines[b].length ? lines[a].length > lines[b].length : a < b;
  });
  const auto dup2 = static_cast<float>(p_.duplicate_px * p_.duplicate_px);
  for (const std::uint32_t i : order_) {
    bool dup = false;
    for (std::size_t j = 0; j < kept_.size() && !dup; ++j) {
      const float dx = kept_[j].mx - lines[i].mx, dy = kept_[j].my - lines[i].my;
      dup = dx * dx + dy * dy <= dup2;
    }
    if (!dup) (void)kept_.push_back(lines[i]);
  }

  // Groups: top to bottom by midpoint, each line chains to the next unused line that is
  // parallel to the group's first (within group_slope_deg), overlaps the previous one
  // horizontally (stacked) and lies at most group_window_px below it.
  std::sort(kept_.begin(), kept_.end(), [](const ImageLine& a, const ImageLine& b) {
    return a.my != b.my ? a.my < b.my : a.mx < b.mx;
  });
  grouped_.clear();
  groups_.clear();
  const std::size_t m = kept_.size();
  for (std::size_t i = 0; i < m; ++i) {
    used_[i] = 0;
    kept_[i].depth_m = depth != nullptr ? edge_depth_at(depth, kept_[i].mx, kept_[i].my) : 0.0F;
  }
  const auto depth_gap = static_cast<float>(p_.group_depth_gap_m);
  const auto slope_tol = static_cast<float>(p_.group_slope_deg);
  const auto window = static_cast<float>(p_.group_window_px);
  const double cp = std::cos(tilt.pitch), sp = std::sin(tilt.pitch);
  const double cr = std::cos(tilt.roll), sr = std::sin(tilt.roll);
  for (std::size_t i = 0; i < m; ++i) {
    if (used_[i] != 0) continue;
    std::uint32_t members[64];
    std::uint32_t count = 0;
    members[count++] = static_cast<std::uint32_t>(i);
    std::size_t last = i;
    for (std::size_t j = i + 1; j < m && count < 64; ++j) {
      if (kept_[j].my - kept_[last].my > window) break;
      if (used_[j] != 0) continue;
      if (std::fabs(kept_[j].angle_deg - kept_[i].angle_deg) >= slope_tol) continue;
      const ImageLine& a = kept_[last];
      const ImageLine& b = kept_[j];
      if (b.x1 < a.x0 || b.x0 > a.x1) continue;  // not stacked
      if (b.my - a.my < 1.0F) continue;          // same row: not stacked either
      if (depth_gap > 0.0F && a.depth_m > 0.0F && b.depth_m > 0.0F &&
          std::fabs(b.depth_m - a.depth_m) > depth_gap) {
        continue;
      }
      members[count++] = static_cast<std::uint32_t>(j);
      last = j;
    }
    if (count < p_.min_group_lines) continue;
    LineGroup g;
    g.first = static_cast<std::uint32_t>(grouped_.size());
    g.depth_ok = true;
    // Bottom (nearest) edge first.
    for (std::uint32_t q = count; q-- > 0;) {
      ImageLine l = kept_[members[q]];
      if (!(l.depth_m > 0.0F && l.depth_m <= p_.max_range_m)) g.depth_ok = false;
      // Camera body frame (x forward, y left, z up) from the optical ray, then level it.
      const double z = l.depth_m;
      const double fwd = z, left = -(l.mx - k_.cx) / k_.fx * z, up = -(l.my - k_.cy) / k_.fy * z;
      const double up_r = sr * left + cr * up;
      l.fwd = static_cast<float>(cp * fwd + sp * up_r);
      l.up = static_cast<float>(-sp * fwd + cp * up_r);
      if (!grouped_.push_back(l)) break;
      ++g.count;
    }
    if (!g.depth_ok) {
      ++depth_rejected_;
      (void)grouped_.resize(g.first);
      continue;
    }
    for (std::uint32_t q = 0; q < count; ++q) used_[members[q]] = 1;
    if (groups_.size() == groups_.capacity()) break;
    make_feature(g, depth, tilt, features_[groups_.size()]);
    (void)groups_.push_back(g);
  }
}

void StairVision::make_feature(const LineGroup& g, const std::uint16_t* depth,
                               const CameraTilt& tilt, FeatureVector& out) const {
  const ImageLine* l = grouped_.data() + g.first;
  const std::uint32_t n = std::min<std::uint32_t>(g.count, kThesisDim);
  out = FeatureVector{};
  if (p_.features == StairFeatures::kThesisDepth) {
    out.dim = kThesisDim;
    for (std::uint32_t i = 0; i < n; ++i) out.v[i] = l[i].depth_m / p_.max_range_m;
    return;
  }
  // The depth profile up the group's middle, levelled with the camera's tilt: a flight
  // climbs it as a staircase, alternating risers (height without distance) and treads
  // (distance without height); blinds, tiles and shelf fronts on a wall climb without moving
  // away, floor patterns move away without climbing, a ramp does both at once.
  out.dim = kStairFeatureDim;
  const std::uint32_t c = g.count;
  const ImageLine& bottom = l[0];
  const ImageLine& top = l[c - 1];
  float xl = -1e9F, xr = 1e9F;
  double len_m = 0.0, mean_rise = 0.0, rise2 = 0.0;
  for (std::uint32_t i = 0; i < c; ++i) {
    xl = std::max(xl, l[i].x0);
    xr = std::min(xr, l[i].x1);
    len_m += l[i].length * l[i].depth_m / k_.fx;
    if (i > 0) {
      const double r = l[i].up - l[i - 1].up;
      mean_rise += r;
      rise2 += r * r;
    }
  }
  const double edges = c > 1 ? c - 1.0 : 1.0;
  mean_rise /= edges;
  const double rise_sd = std::sqrt(std::max(0.0, rise2 / edges - mean_rise * mean_rise));
  const float col = xr >= xl ? 0.5F * (xl + xr) : 0.5F * (bottom.mx + top.mx);
  const double cp = std::cos(tilt.pitch), sp = std::sin(tilt.pitch);
  const double cr = std::cos(tilt.roll), sr = std::sin(tilt.roll);
  constexpr int kSamples = 24;
  double fwd[kSamples], up[kSamples];
  int valid = 0;
  const float y_lo = bottom.my + 6.0F, y_hi = top.my - 6.0F;
  for (int i = 0; i < kSamples; ++i) {
    const float y = y_lo + (y_hi - y_lo) * static_cast<float>(i) / (kSamples - 1);
    const float z = depth_at(depth, col, y);
    if (z <= 0.0F) continue;
    const double f = z, left = -(col - k_.cx) / k_.fx * z, u = -(y - k_.cy) / k_.fy * z;
    const double up_r = sr * left + cr * u;
    fwd[valid] = cp * f + sp * up_r;
    up[valid] = -sp * f + cp * up_r;
    ++valid;
  }
  double path_up = 0, path_fwd = 0, jump = 0, deviation = 0;
  int alternations = 0, last_kind = 0;
  for (int i = 1; i < valid; ++i) {
    const double du = up[i] - up[i - 1], df = fwd[i] - fwd[i - 1];
    const double step = std::hypot(du, df);
    if (step > 0.15) {  // an occlusion edge, not a surface
      jump = std::max(jump, step);
      continue;
    }
    path_up += std::fabs(du);
    path_fwd += std::fabs(df);
    const int kind = std::fabs(du) > std::fabs(df) + 0.01   ? 1
                     : std::fabs(df) > std::fabs(du) + 0.01 ? 2
                                                            : 0;
    if (kind != 0 && last_kind != 0 && kind != last_kind) ++alternations;
    if (kind != 0) last_kind = kind;
  }
  double total_up = 0, total_fwd = 0;
  if (valid >= 2) {
    total_up = up[valid - 1] - up[0];
    total_fwd = fwd[valid - 1] - fwd[0];
    const double len = std::hypot(total_up, total_fwd);
    for (int i = 0; i < valid && len > 1e-6; ++i) {
      const double d = std::fabs((fwd[i] - fwd[0]) * total_up - (up[i] - up[0]) * total_fwd) / len;
      deviation = std::max(deviation, d);
    }
  }
  const auto clampf = [](double v) { return static_cast<float>(std::clamp(v, -3.0, 3.0)); };
  out.v[0] = static_cast<float>(n) / kThesisDim;
  out.v[1] = bottom.fwd / p_.max_range_m;
  out.v[2] = clampf(2.0 * total_up);
  out.v[3] = clampf(2.0 * total_fwd);
  out.v[4] = clampf(2.0 * path_up);
  out.v[5] = clampf(2.0 * path_fwd);
  out.v[6] = clampf(alternations / 8.0);
  out.v[7] = path_up + path_fwd > 1e-6 ? static_cast<float>(path_up / (path_up + path_fwd)) : 0.0F;
  out.v[8] = clampf(std::min(jump, 1.0));
  out.v[9] = static_cast<float>(valid) / kSamples;
  out.v[10] = clampf(4.0 * mean_rise);
  out.v[11] = clampf(3.0 * (top.fwd - bottom.fwd) / edges);
  out.v[12] = clampf(4.0 * rise_sd);
  out.v[13] = clampf(len_m / c / 2.0);
  out.v[14] = clampf(4.0 * deviation);
  // Where the bottom edge is above the floor: a flight starts at the floor, wall patterns and
  // shelf boards anywhere.
  out.v[15] = clampf(2.0 * (tilt.height + bottom.up));
}

CameraTilt tilt_of(const core::Pose3& world_from_cam) {
  // R = Rz(yaw) Ry(pitch) Rx(roll): r[6] = -sin(pitch), r[7] = cos(pitch) sin(roll),
  // r[8] = cos(pitch) cos(roll).
  const double* r = world_from_cam.r;
  return {std::asin(std::clamp(-r[6], -1.0, 1.0)), std::atan2(r[7], r[8]), world_from_cam.t.z};
}

bool project_stairs(const StairVision& v, const LineGroup& g, const std::uint16_t* depth,
                    const core::Pose3& world_from_cam, double score, Stairs& out) {
  if (g.count < 2) return false;
  const hal::CameraIntrinsics& k = v.intrinsics();
  auto point = [&](float u, float y, core::Vec3& p) {
    const float z = v.edge_depth_at(depth, u, y);
    if (z <= 0.0F) return false;
    p = world_from_cam.apply({z, -(u - k.cx) / k.fx * z, -(y - k.cy) / k.fy * z});
    return true;
  };
  auto ends = [&](const ImageLine& l, core::Vec3& a, core::Vec3& b) {
    const float dx = 0.1F * (l.x1 - l.x0), dy = 0.1F * (l.y1 - l.y0);
    return point(l.x0 + dx, l.y0 + dy, a) && point(l.x1 - dx, l.y1 - dy, b);
  };
  const ImageLine* lines = v.group_lines() + g.first;
  core::Vec3 a, b, c, d;
  if (!ends(lines[0], a, b) || !ends(lines[g.count - 1], c, d)) return false;
  const double ex = b.x - a.x, ey = b.y - a.y;
  const double span = std::hypot(ex, ey);
  const double width = span / 0.8;  // the points are 10 % in from each end
  if (width < 0.1) return false;
  // Across the edges, pointing away from the camera: the way the flight climbs.
  double nx = -ey / span, ny = ex / span;
  const core::Vec3 m0 = (a + b) * 0.5, m1 = (c + d) * 0.5;
  const core::Vec3 cam = world_from_cam.t;
  if (nx * (m0.x - cam.x) + ny * (m0.y - cam.y) < 0) nx = -nx, ny = -ny;
  const double run_total = (m1.x - m0.x) * nx + (m1.y - m0.y) * ny;
  const double rise_total = m1.z - m0.z;
  if (run_total <= 0.0 || rise_total <= 0.0) return false;
  const std::uint32_t steps = g.count - 1;
  out = Stairs{};
  out.rise = rise_total / steps;
  out.run = run_total / steps;
  out.steps = steps;
  out.width = width;
  // The bottom edge is the first nosing or the first riser's foot; the footprint runs from
  // one run before it to the top edge.
  out.length = run_total + out.run;
  const double mid = 0.5 * (run_total - out.run);
  out.x = m0.x + nx * mid;
  out.y = m0.y + ny * mid;
  out.yaw = std::atan2(ny, nx);
  out.score = score;
  return true;
}

}  // namespace strider::perception
