#pragma once
// Deterministic simulated sensors: ray casting into a SimWorld from the SimBody's pose, noise
// from a seeded Rng, data produced when the SimClock says it is due. Tests drive them through
// the clock, the body and the world.
#include <cstdint>

#include "strider/core/arena.hpp"
#include "strider/core/fixed_vector.hpp"
#include "strider/core/geometry.hpp"
#include "strider/core/rng.hpp"
#include "strider/hal/clock.hpp"
#include "strider/hal/imu.hpp"
#include "strider/hal/laser_scanner.hpp"
#include "strider/hal/rgbd_camera.hpp"
#include "strider/hal/sim/sim_world.hpp"
#include "strider/hal/spinning_lidar.hpp"

namespace strider::hal::sim {

// Range noise: sigma_near up to near_limit metres, sigma_far beyond.
struct RangeNoise {
  double sigma_near = 0.01;
  double sigma_far = 0.03;
  double near_limit = 10.0;
};

struct SimScannerConfig {
  LaserScannerInfo info{};
  core::Pose3 mount{};  // sensor in the robot body frame; the scan plane is the sensor's xy
  RangeNoise noise{};
  std::uint64_t seed = 1;
};

class SimLaserScanner final : public LaserScanner {
 public:
  SimLaserScanner(const SimScannerConfig& cfg, const Clock& clock, const SimWorld& world,
                  const SimBody& body);
  [[nodiscard]] const LaserScannerInfo& info() const override { return cfg_.info; }
  [[nodiscard]] core::Status read_scan(LaserScan& scan) override;
  [[nodiscard]] std::uint64_t skipped_scans() const { return skipped_; }

 private:
  SimScannerConfig cfg_;
  const Clock& clock_;
  const SimWorld& world_;
  const SimBody& body_;
  core::Rng rng_;
  std::int64_t next_index_ = 0;  // scan k starts at k * scan_period
  std::uint64_t skipped_ = 0;
  std::uint32_t sequence_ = 0;
};

struct SimSpinningLidarConfig {
  std::uint16_t channels = 16;
  float fov_min_deg = -15.0F;  // lowest channel elevation
  float fov_max_deg = 15.0F;
  float azimuth_step_deg = 0.2F;
  float rate_hz = 10.0F;
  float range_min = 0.2F;
  float range_max = 100.0F;
  std::uint32_t max_points_per_batch = 16 * 1800;
  core::Pose3 mount{};
  RangeNoise noise{};
  std::uint64_t seed = 2;
};

class SimSpinningLidar final : public SpinningLidar {
 public:
  SimSpinningLidar(const SimSpinningLidarConfig& cfg, const Clock& clock, const SimWorld& world,
                   const SimBody& body);
  [[nodiscard]] const SpinningLidarInfo& info() const override { return info_; }
  [[nodiscard]] core::Status read(LidarBatch& batch) override;

 private:
  SimSpinningLidarConfig cfg_;
  SpinningLidarInfo info_{};
  const Clock& clock_;
  const SimWorld& world_;
  const SimBody& body_;
  core::Rng rng_;
  std::int64_t next_firing_ = 0;
  std::uint32_t firings_per_rev_ = 0;
  core::TimeNs firing_period_ = 0;
};

struct SimRgbdConfig {
  CameraIntrinsics intrinsics{};
  float rate_hz = 30.0F;
  float range_max = 10.0F;
  double depth_noise_k = 0.001;  // sigma = k * z^2 (m)
  core::Pose3 mount{};           // camera body (x forward, z up) in the robot frame
  std::uint64_t seed = 3;
};

class SimRgbdCamera final : public RgbdCamera {
 public:
  SimRgbdCamera(const SimRgbdConfig& cfg, const Clock& clock, const SimWorld& world,
                const SimBody& body);
  // Precomputes every pixel's ray in the camera body frame.
  [[nodiscard]] bool init(core::Arena& arena);
  [[nodiscard]] const CameraIntrinsics& intrinsics() const override { return cfg_.intrinsics; }
  [[nodiscard]] core::Status read_frame(RgbdFrame& frame) override;

 private:
  SimRgbdConfig cfg_;
  const Clock& clock_;
  const SimWorld& world_;
  const SimBody& body_;
  core::Rng rng_;
  core::FixedVector<core::Vec3> rays_;  // unit ray per pixel, camera body frame
  core::FixedVector<float> axis_cos_;   // cosine between the ray and the optical axis
  core::TimeNs period_;
  std::int64_t next_index_;  // frame k is exposed at k * period_
  std::uint32_t sequence_ = 0;
};

struct SimImuConfig {
  float rate_hz = 200.0F;
  double accel_sigma = 0.02;  // m/s^2
  double gyro_sigma = 0.002;  // rad/s
  std::uint64_t seed = 4;
};

class SimImu final : public Imu {
 public:
  SimImu(const SimImuConfig& cfg, const Clock& clock, const SimBody& body);
  [[nodiscard]] core::Status read(std::span<ImuSample> out, std::size_t& count) override;

 private:
  SimImuConfig cfg_;
  const Clock& clock_;
  const SimBody& body_;
  core::Rng rng_;
  core::TimeNs period_;
  std::int64_t next_index_;  // sample k is taken at k * period_
};

}  // namespace strider::hal::sim
