#include "strider/hal/sim/sim_sensors.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace strider::hal::sim {

namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

double noisy(core::Rng& rng, const RangeNoise& n, double r) {
  return r + rng.normal() * (r <= n.near_limit ? n.sigma_near : n.sigma_far);
}

}  // namespace

SimLaserScanner::SimLaserScanner(const SimScannerConfig& cfg, const Clock& clock,
                                 const SimWorld& world, const SimBody& body)
    : cfg_(cfg),
      clock_(clock),
      world_(world),
      body_(body),
      rng_(cfg.seed),
      // The scanner is switched on now: with a clock that did not start at zero (the host
      // clock) its first scan is the one that begins now.
      next_index_(clock.now() / cfg.info.scan_period) {}

core::Status SimLaserScanner::read_scan(LaserScan& scan) {
  const LaserScannerInfo& in = cfg_.info;
  if (scan.ranges.size() < in.steps) {
    return {core::StatusCode::kInvalidArgument, "scan buffer smaller than the scanner's steps"};
  }
  // Scan k is complete at (k + 1) * period; hand out only the newest complete one.
  const std::int64_t complete = clock_.now() / in.scan_period;  // scans finished so far
  if (complete <= next_index_) return core::Status::no_data();
  skipped_ += static_cast<std::uint64_t>(complete - 1 - next_index_);
  const std::int64_t k = complete - 1;
  next_index_ = complete;

  const core::Pose3 world_from_sensor = body_.pose.to_pose3().compose(cfg_.mount);
  const core::Vec3 origin = world_from_sensor.t;
  const bool want_intensity = in.has_intensities && scan.intensities.size() >= in.steps;
  for (std::uint32_t i = 0; i < in.steps; ++i) {
    const double a = in.angle_min + static_cast<double>(i) * in.angle_increment;
    const core::Vec3 dir = world_from_sensor.rotate({std::cos(a), std::sin(a), 0.0});
    const double hit = world_.cast(origin, dir, in.range_max);
    float r = std::numeric_limits<float>::quiet_NaN();
    if (hit > 0.0) {
      const double m = noisy(rng_, cfg_.noise, hit);
      if (m >= in.range_min && m <= in.range_max) r = static_cast<float>(m);
    }
    scan.ranges[i] = r;
    if (want_intensity) scan.intensities[i] = std::isnan(r) ? 0.0F : 1000.0F;
  }
  scan.stamp = k * in.scan_period;
  scan.count = in.steps;
  scan.sequence = sequence_++;
  return core::Status::ok();
}

SimSpinningLidar::SimSpinningLidar(const SimSpinningLidarConfig& cfg, const Clock& clock,
                                   const SimWorld& world, const SimBody& body)
    : cfg_(cfg), clock_(clock), world_(world), body_(body), rng_(cfg.seed) {
  firings_per_rev_ = static_cast<std::uint32_t>(std::lround(360.0 / cfg.azimuth_step_deg));
  firing_period_ = static_cast<core::TimeNs>(1e9 / (cfg.rate_hz * firings_per_rev_));
  info_.channels = cfg.channels;
  info_.max_points_per_batch = cfg.max_points_per_batch;
  info_.rpm = cfg.rate_hz * 60.0F;
  info_.range_min = cfg.range_min;
  info_.range_max = cfg.range_max;
  next_firing_ = clock.now() / firing_period_;
}

core::Status SimSpinningLidar::read(LidarBatch& batch) {
  const std::int64_t due = clock_.now() / firing_period_;  // firings finished so far
  if (due <= next_firing_) return core::Status::no_data();
  const std::size_t capacity =
      std::min<std::size_t>(batch.points.size(), info_.max_points_per_batch);
  const core::Pose3 world_from_sensor = body_.pose.to_pose3().compose(cfg_.mount);
  const double step =
      cfg_.channels > 1 ? (cfg_.fov_max_deg - cfg_.fov_min_deg) / (cfg_.channels - 1) : 0.0;
  batch.stamp = next_firing_ * firing_period_;
  batch.count = 0;
  batch.sweep_complete = false;
  while (next_firing_ < due && batch.count + cfg_.channels <= capacity) {
    const std::int64_t f = next_firing_++;
    const std::uint32_t az_index = static_cast<std::uint32_t>(f % firings_per_rev_);
    const double az = az_index * cfg_.azimuth_step_deg * kDegToRad;
    for (std::uint16_t ch = 0; ch < cfg_.channels; ++ch) {
      const double el = (cfg_.fov_min_deg + ch * step) * kDegToRad;
      const core::Vec3 d_sensor{std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                std::sin(el)};
      const double hit =
          world_.cast(world_from_sensor.t, world_from_sensor.rotate(d_sensor), cfg_.range_max);
      if (hit <= 0.0) continue;
      const double r = noisy(rng_, cfg_.noise, hit);
      if (r < cfg_.range_min || r > cfg_.range_max) continue;
      LidarPoint& p = batch.points[batch.count++];
      p.x = static_cast<float>(d_sensor.x * r);
      p.y = static_cast<float>(d_sensor.y * r);
      p.z = static_cast<float>(d_sensor.z * r);
      p.intensity = 100.0F;
      p.dt_ns = static_cast<std::int32_t>(f * firing_period_ - batch.stamp);
      p.ring = ch;
      p.azimuth_centideg = static_cast<std::uint16_t>(std::lround(az / kDegToRad * 100.0));
    }
    if (az_index + 1 == firings_per_rev_) {
      batch.sweep_complete = true;
      break;  // a batch never spans two revolutions
    }
  }
  return core::Status::ok();
}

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
  const CameraIntrinsics& k = cfg_.intrinsics;
  const std::size_t pixels = static_cast<std::size_t>(k.width) * k.height;
  if (!rays_.init(arena, pixels) || !axis_cos_.init(arena, pixels)) return false;
  for (std::uint32_t v = 0; v < k.height; ++v) {
    for (std::uint32_t u = 0; u < k.width; ++u) {
      // Optical ray (x right, y down, z forward) in the camera body frame (x fwd, y left, z up).
      const double xo = (u + 0.5 - k.cx) / k.fx, yo = (v + 0.5 - k.cy) / k.fy;
      const double inv = 1.0 / std::sqrt(xo * xo + yo * yo + 1.0);
      if (!rays_.push_back({inv, -xo * inv, -yo * inv}) ||
          !axis_cos_.push_back(static_cast<float>(inv))) {
        return false;
      }
    }
  }
  return true;
}

core::Status SimRgbdCamera::read_frame(RgbdFrame& frame) {
  const CameraIntrinsics& k = cfg_.intrinsics;
  const std::size_t pixels = static_cast<std::size_t>(k.width) * k.height;
  if (rays_.size() != pixels) return {core::StatusCode::kUnavailable, "camera not initialised"};
  if (frame.color.size() < pixels * 3 || frame.depth.size() < pixels) {
    return {core::StatusCode::kInvalidArgument, "frame buffers smaller than the camera image"};
  }
  const std::int64_t complete = clock_.now() / period_;
  if (complete <= next_index_) return core::Status::no_data();
  next_index_ = complete;

  const core::Pose3 world_from_cam = body_.pose.to_pose3().compose(cfg_.mount);
  for (std::size_t i = 0; i < pixels; ++i) {
    const double c = axis_cos_[i];
    const double hit =
        world_.cast(world_from_cam.t, world_from_cam.rotate(rays_[i]), cfg_.range_max / c);
    std::uint16_t depth = 0;
    std::uint8_t shade = 0;
    if (hit > 0.0) {
      const double z = hit * c;  // depth along the optical axis
      const double zn = z + rng_.normal() * cfg_.depth_noise_k * z * z;
      if (zn > 0.0 && zn <= cfg_.range_max) {
        depth = static_cast<std::uint16_t>(std::lround(zn / k.depth_scale));
        shade = static_cast<std::uint8_t>(255.0 * (1.0 - zn / cfg_.range_max));
      }
    }
    frame.depth[i] = depth;
    frame.color[3 * i] = frame.color[3 * i + 1] = frame.color[3 * i + 2] = shade;
  }
  frame.color_stamp = frame.depth_stamp = (complete - 1) * period_;
  frame.sequence = sequence_++;
  return core::Status::ok();
}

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
  while (next_index_ < due && count < out.size()) {
    ImuSample& s = out[count++];
    s.stamp = next_index_++ * period_;
    s.accel[0] = static_cast<float>(rng_.normal() * cfg_.accel_sigma);
    s.accel[1] = static_cast<float>(rng_.normal() * cfg_.accel_sigma);
    s.accel[2] = static_cast<float>(9.80665 + rng_.normal() * cfg_.accel_sigma);
    for (float& g : s.gyro) g = static_cast<float>(rng_.normal() * cfg_.gyro_sigma);
    const double half = 0.5 * body_.pose.yaw;
    s.has_attitude = true;
    s.attitude[0] = static_cast<float>(std::cos(half));
    s.attitude[1] = s.attitude[2] = 0.0F;
    s.attitude[3] = static_cast<float>(std::sin(half));
  }
  return count == 0 ? core::Status::no_data() : core::Status::ok();
}

}  // namespace strider::hal::sim
