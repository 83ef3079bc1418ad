#include "strider/hal/sim/sim_sensors.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

namespace strider::hal::sim {

namespace {

static_assert(std::endian::native == std::endian::little, "colour stores assume little endian");
using V4f = float __attribute__((vector_size(16)));
using V4i = std::int32_t __attribute__((vector_size(16)));

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInfF = std::numeric_limits<float>::infinity();

double sigma_at(const RangeNoise& n, double r) {
  return r <= n.near_limit ? n.sigma_near : n.sigma_far;
}

// Diffuse reflectivity per surface class, for intensities and camera albedo.
double reflectivity(Surface k) {
  switch (k) {
    case Surface::kFloor:
      return 0.45;
    case Surface::kCeiling:
      return 0.9;
    case Surface::kStair:
      return 0.55;
    case Surface::kBox:
      return 0.6;
    default:
      return 0.8;
  }
}

core::Vec3 rotate_yaw(double c, double s, const core::Vec3& v) {
  return {c * v.x - s * v.y, s * v.x + c * v.y, v.z};
}

}  // namespace

// ---------------------------------------------------------------------------- laser scanner

SimLaserScanner::SimLaserScanner(const SimScannerConfig& cfg, const Clock& clock,
                                 const SimWorld& world, const SimBody& body)
    : cfg_(cfg),
      clock_(clock),
      world_(world),
      body_(body),
      rng_(cfg.seed),
      cos_grazing_(std::cos(cfg.noise.grazing_deg * kDegToRad)),
      // The scanner is switched on now: with a clock that did not start at zero (the host
      // clock) its first scan is the one that begins now.
      next_index_(clock.now() / cfg.info.scan_period) {}

bool SimLaserScanner::init(core::Arena& arena) {
  const LaserScannerInfo& in = cfg_.info;
  const std::size_t n = in.steps;
  if (!scratch_.init(arena, world_.solid_count(), n) || !dirs_.init(arena, n) ||
      !order_.init(arena, n) || !slopes_.init(arena, n) || !hits_.init(arena, n) ||
      !hits_.resize(n) || !slopes_.resize(n)) {
    return false;
  }
  for (std::uint32_t i = 0; i < n; ++i) {
    const double a = in.angle_min + static_cast<double>(i) * in.angle_increment;
    (void)dirs_.push_back(cfg_.mount.rotate({std::cos(a), std::sin(a), 0.0}));
  }
  // A scan plane whose normal is horizontal contains the vertical: its rays fall into two
  // horizontal directions (and straight up / down), so two grid walks serve the whole scan.
  const core::Vec3 normal = cfg_.mount.rotate({0, 0, 1});
  fan_ = std::fabs(normal.z) < 1e-6;
  if (fan_) {
    for (const core::Vec3& d : dirs_) {
      const double h = std::hypot(d.x, d.y);
      if (h > 1e-6) {
        ex_ = d.x / h;
        ey_ = d.y / h;
        break;
      }
    }
    for (int pass = 0; pass < 3; ++pass) {
      for (std::uint32_t i = 0; i < n; ++i) {
        const core::Vec3& d = dirs_[i];
        const double along = d.x * ex_ + d.y * ey_;
        const int group = std::fabs(along) <= 1e-9 ? 2 : (along > 0 ? 0 : 1);
        if (group != pass) continue;
        slopes_[order_.size()] = group == 2 ? 0.0 : d.z / std::fabs(along);
        (void)order_.push_back(i);
      }
      if (pass == 0) n_plus_ = order_.size();
      if (pass == 1) n_minus_ = order_.size() - n_plus_;
    }
  }
  return true;
}

void SimLaserScanner::finish_beam(std::uint32_t i, const Hit& h, const core::Vec3& dir,
                                  float* ranges, float* intensities, bool noise) {
  const LaserScannerInfo& in = cfg_.info;
  float r = kNaN;
  float intensity = 0.0F;
  if (h.valid()) {
    const double cos_inc = std::fabs(dir.dot(h.normal));
    if (cos_inc >= cos_grazing_) {
      const double m = noise ? h.range + rng_.normal() * sigma_at(cfg_.noise, h.range) : h.range;
      if (m >= in.range_min && m <= in.range_max) {
        r = static_cast<float>(m);
        intensity = static_cast<float>(4000.0 * reflectivity(h.kind) * cos_inc);
      }
    }
  }
  ranges[i] = r;
  if (intensities != nullptr) intensities[i] = intensity;
}

void SimLaserScanner::simulate(const core::Pose2& body, float* ranges, float* intensities,
                               bool noise) {
  const LaserScannerInfo& in = cfg_.info;
  const double c = std::cos(body.yaw), s = std::sin(body.yaw);
  const core::Vec3 origin = rotate_yaw(c, s, cfg_.mount.t) + core::Vec3{body.x, body.y, 0.0};
  if (fan_) {
    const double ux = c * ex_ - s * ey_, uy = s * ex_ + c * ey_;
    world_.cast_column(origin, ux, uy, {slopes_.data(), n_plus_}, in.range_max,
                       {hits_.data(), n_plus_}, scratch_);
    world_.cast_column(origin, -ux, -uy, {slopes_.data() + n_plus_, n_minus_}, in.range_max,
                       {hits_.data() + n_plus_, n_minus_}, scratch_);
    for (std::size_t k = n_plus_ + n_minus_; k < order_.size(); ++k) {
      hits_[k] = world_.cast(origin, rotate_yaw(c, s, dirs_[order_[k]]), in.range_max, scratch_);
    }
    for (std::size_t k = 0; k < order_.size(); ++k) {
      const std::uint32_t i = order_[k];
      finish_beam(i, hits_[k], rotate_yaw(c, s, dirs_[i]), ranges, intensities, noise);
    }
  } else {
    for (std::uint32_t i = 0; i < in.steps; ++i) {
      const core::Vec3 d = rotate_yaw(c, s, dirs_[i]);
      finish_beam(i, world_.cast(origin, d, in.range_max, scratch_), d, ranges, intensities, noise);
    }
  }
}

namespace {
// The body dt seconds from the state, at its speed and turn rate (over one sweep, tens of
// milliseconds, the robot's acceleration moves it by well under a millimetre more).
core::Pose2 extrapolate(const BodyState& b, double dt) {
  const double mid = b.pose.yaw + 0.5 * b.yaw_rate * dt;
  return {b.pose.x + b.speed * dt * std::cos(mid), b.pose.y + b.speed * dt * std::sin(mid),
          b.pose.yaw + b.yaw_rate * dt};
}
}  // namespace

void SimLaserScanner::simulate_sweep(const BodyState& body, core::TimeNs now,
                                     core::TimeNs first_beam, float* ranges, float* intensities,
                                     bool noise) {
  const LaserScannerInfo& in = cfg_.info;
  if (fan_) {
    // The fan's column casts share one pose: the sweep's middle.
    const core::TimeNs mid =
        first_beam + in.time_increment * static_cast<core::TimeNs>(in.steps) / 2;
    simulate(extrapolate(body, core::to_seconds(mid - now)), ranges, intensities, noise);
    return;
  }
  // Each beam from where the robot was when the mirror pointed it: a moving robot's scan is
  // skewed as a real sweep is, and the localizer's de-skew has something true to undo.
  for (std::uint32_t i = 0; i < in.steps; ++i) {
    const core::TimeNs t = first_beam + in.time_increment * static_cast<core::TimeNs>(i);
    const core::Pose2 p = extrapolate(body, core::to_seconds(t - now));
    const double c = std::cos(p.yaw), s = std::sin(p.yaw);
    const core::Vec3 origin = rotate_yaw(c, s, cfg_.mount.t) + core::Vec3{p.x, p.y, 0.0};
    const core::Vec3 d = rotate_yaw(c, s, dirs_[i]);
    finish_beam(i, world_.cast(origin, d, in.range_max, scratch_), d, ranges, intensities, noise);
  }
}

core::Status SimLaserScanner::read_scan(LaserScan& scan) {
  const LaserScannerInfo& in = cfg_.info;
  if (dirs_.size() != in.steps) return {core::StatusCode::kUnavailable, "scanner not initialised"};
  if (scan.ranges.size() < in.steps) {
    return {core::StatusCode::kInvalidArgument, "scan buffer smaller than the scanner's steps"};
  }
  // Scan k is complete at (k + 1) * period; hand out only the newest complete one.
  const std::int64_t complete = clock_.now() / in.scan_period;  // scans finished so far
  if (complete <= next_index_) return core::Status::no_data();
  skipped_ += static_cast<std::uint64_t>(complete - 1 - next_index_);
  const std::int64_t k = complete - 1;
  next_index_ = complete;
  if (faults_.dropout()) return core::Status::no_data();  // nothing arrives on the wire

  const bool want_intensity = in.has_intensities && scan.intensities.size() >= in.steps;
  float* intens = want_intensity ? scan.intensities.data() : nullptr;
  if (faults_.corrupt()) {
    for (std::uint32_t i = 0; i < in.steps; ++i) {
      scan.ranges[i] = i % 7 == 0 ? kInfF : kNaN;
      if (intens != nullptr) intens[i] = 0.0F;
    }
  } else {
    const SimCost::Scope cost(cost_, SimCost::kScanners);
    simulate_sweep(body_.state(), clock_.now(), k * in.scan_period, scan.ranges.data(), intens,
                   true);
  }
  scan.stamp = k * in.scan_period;  // step 0's time
  scan.count = in.steps;
  scan.sequence = sequence_++;
  return core::Status::ok();
}

// ---------------------------------------------------------------------------- spinning lidar

SimSpinningLidar::SimSpinningLidar(const SimSpinningLidarConfig& cfg, const Clock& clock,
                                   const SimWorld& world, const SimBody& body)
    : cfg_(cfg),
      clock_(clock),
      world_(world),
      body_(body),
      rng_(cfg.seed),
      cos_grazing_(std::cos(cfg.noise.grazing_deg * kDegToRad)) {
  firings_per_rev_ = static_cast<std::uint32_t>(std::lround(360.0 / cfg.azimuth_step_deg));
  firing_period_ = static_cast<core::TimeNs>(1e9 / (cfg.rate_hz * firings_per_rev_));
  info_.channels = cfg.channels;
  info_.max_points_per_batch = cfg.max_points_per_batch;
  info_.rpm = cfg.rate_hz * 60.0F;
  info_.range_min = cfg.range_min;
  info_.range_max = cfg.range_max;
  next_firing_ = clock.now() / firing_period_;
}

bool SimSpinningLidar::init(core::Arena& arena) {
  const std::size_t n = cfg_.channels;
  if (!scratch_.init(arena, world_.solid_count(), n) || !slopes_.init(arena, n) ||
      !cos_el_.init(arena, n) || !sin_el_.init(arena, n) || !hits_.init(arena, n) ||
      !hits_.resize(n)) {
    return false;
  }
  const double step =
      cfg_.channels > 1 ? (cfg_.fov_max_deg - cfg_.fov_min_deg) / (cfg_.channels - 1) : 0.0;
  for (std::size_t ch = 0; ch < n; ++ch) {
    const double el = (cfg_.fov_min_deg + static_cast<double>(ch) * step) * kDegToRad;
    (void)slopes_.push_back(std::tan(el));
    (void)cos_el_.push_back(std::cos(el));
    (void)sin_el_.push_back(std::sin(el));
  }
  level_ = cfg_.mount.rotate({0, 0, 1}).z > 1.0 - 1e-9;
  if (!cos_az_.init(arena, firings_per_rev_) || !sin_az_.init(arena, firings_per_rev_))
    return false;
  for (std::uint32_t i = 0; i < firings_per_rev_; ++i) {
    const double az = i * static_cast<double>(cfg_.azimuth_step_deg) * kDegToRad;
    (void)cos_az_.push_back(std::cos(az));
    (void)sin_az_.push_back(std::sin(az));
  }
  return true;
}

core::Status SimSpinningLidar::read(LidarBatch& batch) {
  if (hits_.size() != cfg_.channels)
    return {core::StatusCode::kUnavailable, "lidar not initialised"};
  const std::int64_t due = clock_.now() / firing_period_;  // firings finished so far
  if (due <= next_firing_) return core::Status::no_data();
  if (faults_.dropout()) {
    next_firing_ = due;
    return core::Status::no_data();
  }
  const SimCost::Scope cost(cost_, SimCost::kSpinningLidar);
  const std::size_t capacity =
      std::min<std::size_t>(batch.points.size(), info_.max_points_per_batch);
  const core::Pose3 ws = body_.pose().to_pose3().compose(cfg_.mount);
  const bool corrupt = faults_.corrupt();
  batch.stamp = next_firing_ * firing_period_;
  batch.count = 0;
  batch.sweep_complete = false;
  while (next_firing_ < due && batch.count + cfg_.channels <= capacity) {
    const std::int64_t f = next_firing_++;
    const auto step_index = static_cast<std::uint32_t>(f % firings_per_rev_);
    // Counter-clockwise, or clockwise seen from above as the real sensors turn.
    const std::uint32_t az_index =
        cfg_.clockwise ? (firings_per_rev_ - step_index) % firings_per_rev_ : step_index;
    const double ca = cos_az_[az_index], sa = sin_az_[az_index];
    core::Vec3 u{};
    if (level_) {
      u = ws.rotate({ca, sa, 0.0});  // horizontal and unit: the spin axis is vertical
      world_.cast_column(ws.t, u.x, u.y, {slopes_.data(), slopes_.size()}, cfg_.range_max,
                         {hits_.data(), hits_.size()}, scratch_);
    } else {
      for (std::size_t ch = 0; ch < cfg_.channels; ++ch) {
        hits_[ch] = world_.cast(ws.t, ws.rotate({cos_el_[ch] * ca, cos_el_[ch] * sa, sin_el_[ch]}),
                                cfg_.range_max, scratch_);
      }
    }
    const auto centideg = static_cast<std::uint16_t>(
        std::lround(az_index * static_cast<double>(cfg_.azimuth_step_deg) * 100.0));
    const auto dt = static_cast<std::int32_t>(f * firing_period_ - batch.stamp);
    for (std::uint16_t ch = 0; ch < cfg_.channels; ++ch) {
      const Hit& hit = hits_[ch];
      const double ce = cos_el_[ch], se = sin_el_[ch];
      double r = -1.0;
      double cos_inc = 0.0;
      if (hit.valid()) {
        const core::Vec3 d =
            level_ ? core::Vec3{u.x * ce, u.y * ce, se} : ws.rotate({ce * ca, ce * sa, se});
        cos_inc = std::fabs(d.dot(hit.normal));
        if (cos_inc >= cos_grazing_)
          r = hit.range + rng_.normal() * sigma_at(cfg_.noise, hit.range);
      }
      if (!corrupt && (r < cfg_.range_min || r > cfg_.range_max)) continue;
      LidarPoint& p = batch.points[batch.count++];
      if (corrupt) {
        p.x = p.y = p.z = ch % 5 == 0 ? kInfF : kNaN;
      } else {
        p.x = static_cast<float>(ce * ca * r);
        p.y = static_cast<float>(ce * sa * r);
        p.z = static_cast<float>(se * r);
      }
      p.intensity = static_cast<float>(255.0 * reflectivity(hit.kind) * cos_inc);
      p.dt_ns = dt;
      p.ring = ch;
      p.azimuth_centideg = centideg;
    }
    if (step_index + 1 == firings_per_rev_) {
      batch.sweep_complete = true;
      break;  // a batch never spans two revolutions
    }
  }
  return core::Status::ok();
}

// ---------------------------------------------------------------------------- RGB-D camera

SimRgbdCamera::SimRgbdCamera(const SimRgbdConfig& cfg, const Clock& clock, const SimWorld& world,
                             const SimBody& body)
    : cfg_(cfg),
      clock_(clock),
      world_(world),
      body_(body),
      rng_(cfg.seed),
      period_(static_cast<core::TimeNs>(1e9 / cfg.rate_hz)),
      next_index_(clock.now() / period_) {}

bool SimRgbdCamera::init(core::Arena& arena) {
  if (!renderer_.init(arena, cfg_.intrinsics, world_) || !noise_.init(arena, kNoiseTable)) {
    return false;
  }
  for (std::size_t i = 0; i < kNoiseTable; ++i) {
    (void)noise_.push_back(static_cast<float>(rng_.normal()));
  }
  // Flat-shaded faces under a fixed overhead light: faces of different orientation (a riser and
  // its tread) differ in brightness, so step edges show as lines in the colour image.
  const std::uint32_t faces = renderer_.face_count();
  if (!colour_.init(arena, static_cast<std::size_t>(faces) * kLightLevels) ||
      !light_.init(arena, cfg_.intrinsics.width) || !light_.resize(cfg_.intrinsics.width) ||
      cfg_.intrinsics.width + 1 >= kNoiseTable || cfg_.intrinsics.width % 4 != 0) {
    return false;
  }
  const core::Vec3 light = core::Vec3{0.5, 0.3, 0.8} * (1.0 / std::sqrt(0.25 + 0.09 + 0.64));
  for (std::uint32_t f = 0; f < faces; ++f) {
    std::uint8_t bgr[3] = {0, 0, 0};  // no_face: nothing in view (black)
    if (f != renderer_.no_face()) {
      Surface kind = f == renderer_.floor_face()       ? Surface::kFloor
                     : f == renderer_.floor_face() + 1 ? Surface::kCeiling
                                                       : world_.solid(f / 6).kind;
      double albedo[3] = {0.85, 0.85, 0.85};
      if (kind == Surface::kFloor) albedo[0] = 0.45, albedo[1] = 0.5, albedo[2] = 0.55;
      if (kind == Surface::kBox) albedo[0] = 0.3, albedo[1] = 0.5, albedo[2] = 0.7;
      if (kind == Surface::kStair) albedo[0] = 0.6, albedo[1] = 0.6, albedo[2] = 0.62;
      if (kind == Surface::kWall || kind == Surface::kDoorFrame || kind == Surface::kRecess) {
        albedo[0] = 0.75, albedo[1] = 0.82, albedo[2] = 0.88;
      }
      const double shade = 0.45 + 0.55 * std::max(0.0, renderer_.face_normal(f).dot(light));
      for (int c = 0; c < 3; ++c)
        bgr[c] = static_cast<std::uint8_t>(std::lround(255.0 * albedo[c] * shade));
    }
    for (std::size_t level = 0; level < kLightLevels; ++level) {
      // Light 0..1 in kLightLevels steps; a step is at most 8 grey levels, well below any
      // edge threshold, so the gradient draws no false edges.
      const double l = (static_cast<double>(level) + 0.5) / kLightLevels;
      std::uint32_t px = 0;
      for (int c = 0; c < 3; ++c) {
        px |= static_cast<std::uint32_t>(std::lround(bgr[c] * l)) << (8 * c);
      }
      (void)colour_.push_back(px);
    }
  }
  return true;
}

void SimRgbdCamera::render(const core::Pose2& body, RgbdFrame& frame) {
  const CameraIntrinsics& k = cfg_.intrinsics;
  renderer_.render(body.to_pose3().compose(cfg_.mount));
  const float* __restrict inv = renderer_.inverse_depth();
  const std::uint32_t* __restrict face = renderer_.faces();
  const auto noise_k = static_cast<float>(cfg_.depth_noise_k);
  const float zmin = cfg_.range_min, zmax = cfg_.range_max;
  const float units = 1.0F / k.depth_scale;
  const std::uint32_t* __restrict lit = colour_.data();
  std::uint16_t* __restrict depth_out = frame.depth.data();
  std::uint8_t* __restrict colour_out = frame.color.data();
  std::uint16_t* __restrict light = light_.data();
  const float* __restrict table = noise_.data();
  const std::size_t width = k.width;
  for (std::uint32_t v = 0; v < k.height; ++v) {
    // A random window of the table of normal samples per row: independent along the row, a
    // fresh pattern every row and frame, contiguous (so the loop vectorises) and no
    // transcendental per pixel.
    const float* __restrict n = table + (rng_.next() >> 11) % (kNoiseTable - width);
    const std::size_t row = static_cast<std::size_t>(v) * width;
    // Four pixels at a time with GCC vector extensions (SSE on x86, NEON on arm64); the
    // image width is a multiple of four (checked at init).
    for (std::size_t u = 0; u < width; u += 4) {
      V4f w, g;
      std::memcpy(&w, inv + row + u, sizeof w);
      std::memcpy(&g, n + u, sizeof g);
      const V4i hit = w > 0.0F;
      const V4f one = V4f{} + 1.0F;
      const V4f z = one / (hit ? w : one);
      const V4f zn = z + noise_k * z * z * g;
      const V4i ok = hit & (zn >= zmin) & (zn <= zmax);
      const V4i d = __builtin_convertvector(ok ? zn * units + 0.5F : V4f{}, V4i);
      // The camera's own illuminator falls off with distance: 1 / (1 + 0.05 z) = w / (w + 0.05).
      const float top = static_cast<float>(kLightLevels) - 0.01F;
      // Dithered by the same normal samples so the light steps do not show as bands.
      V4f lf = top * w / (w + 0.05F) + 0.4F * g;
      lf = lf < 0.0F ? V4f{} : (lf > top ? V4f{} + top : lf);
      const V4i l = __builtin_convertvector(hit ? lf : V4f{}, V4i);
      for (int lane = 0; lane < 4; ++lane) {
        depth_out[row + u + static_cast<std::size_t>(lane)] = static_cast<std::uint16_t>(d[lane]);
        light[u + static_cast<std::size_t>(lane)] = static_cast<std::uint16_t>(l[lane]);
      }
    }
    // Colour: the face's shaded BGR at one of kLightLevels illuminations, precomputed; each
    // pixel is stored as four bytes (the fourth is overwritten by the next pixel), except the
    // very last pixel of the image.
    const std::size_t n4 = v + 1 == k.height ? width - 1 : width;
    for (std::size_t u = 0; u < n4; ++u) {
      const std::uint32_t px = lit[face[row + u] * kLightLevels + light[u]];
      std::memcpy(colour_out + 3 * (row + u), &px, 4);  // little-endian: B, G, R, (next)
    }
    if (n4 < width) {
      const std::uint32_t px = lit[face[row + n4] * kLightLevels + light[n4]];
      std::uint8_t* out = colour_out + 3 * (row + n4);
      out[0] = static_cast<std::uint8_t>(px);
      out[1] = static_cast<std::uint8_t>(px >> 8);
      out[2] = static_cast<std::uint8_t>(px >> 16);
    }
  }
}

core::Status SimRgbdCamera::read_frame(RgbdFrame& frame) {
  const CameraIntrinsics& k = cfg_.intrinsics;
  const std::size_t pixels = static_cast<std::size_t>(k.width) * k.height;
  if (noise_.size() != kNoiseTable)
    return {core::StatusCode::kUnavailable, "camera not initialised"};
  if (frame.color.size() < pixels * 3 || frame.depth.size() < pixels) {
    return {core::StatusCode::kInvalidArgument, "frame buffers smaller than the camera image"};
  }
  const std::int64_t complete = clock_.now() / period_;
  if (complete <= next_index_) return core::Status::no_data();
  next_index_ = complete;
  if (faults_.dropout()) return core::Status::no_data();
  {
    const SimCost::Scope cost(cost_, SimCost::kRgbd);
    render(body_.pose(), frame);
  }
  frame.color_stamp = frame.depth_stamp = (complete - 1) * period_;
  frame.sequence = sequence_++;
  return core::Status::ok();
}

// ---------------------------------------------------------------------------- IMU

SimImu::SimImu(const SimImuConfig& cfg, const Clock& clock, const SimBody& body)
    : cfg_(cfg),
      clock_(clock),
      body_(body),
      rng_(cfg.seed),
      period_(static_cast<core::TimeNs>(1e9 / cfg.rate_hz)),
      next_index_(clock.now() / period_) {}

core::Status SimImu::read(std::span<ImuSample> out, std::size_t& count) {
  count = 0;
  const std::int64_t due = clock_.now() / period_ + 1;  // samples at 0, period, ...
  if (faults_.dropout()) {
    next_index_ = due;
    return core::Status::no_data();
  }
  const BodyState b = body_.state();
  while (next_index_ < due && count < out.size()) {
    ImuSample& s = out[count++];
    s.stamp = next_index_++ * period_;
    // Body-frame specific force: tangential and centripetal acceleration plus gravity.
    s.accel[0] = static_cast<float>(b.accel + rng_.normal() * cfg_.accel_sigma);
    s.accel[1] = static_cast<float>(b.speed * b.yaw_rate + rng_.normal() * cfg_.accel_sigma);
    s.accel[2] = static_cast<float>(9.80665 + rng_.normal() * cfg_.accel_sigma);
    s.gyro[0] = static_cast<float>(rng_.normal() * cfg_.gyro_sigma);
    s.gyro[1] = static_cast<float>(rng_.normal() * cfg_.gyro_sigma);
    s.gyro[2] = static_cast<float>(b.yaw_rate + rng_.normal() * cfg_.gyro_sigma);
    const double half = 0.5 * b.pose.yaw;
    s.has_attitude = true;
    s.attitude[0] = static_cast<float>(std::cos(half));
    s.attitude[1] = s.attitude[2] = 0.0F;
    s.attitude[3] = static_cast<float>(std::sin(half));
  }
  return count == 0 ? core::Status::no_data() : core::Status::ok();
}

}  // namespace strider::hal::sim
