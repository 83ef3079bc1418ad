#pragma once
// Deterministic simulated sensors: ray casting (or, for the camera, rasterising) a SimWorld from
// the SimBody's pose, seeded noise, data produced when the clock says it is due. Each sensor
// owns its cast scratch, so they may run on different threads against one const world.
//
// Faults (driven by a mission's fault schedule): a dropout silences the sensor; corrupt ranges
// replace its returns with NaN / inf, as a failing device might send them.
#include <atomic>
#include <cstdint>

#include "strider/core/arena.hpp"
#include "strider/core/fixed_vector.hpp"
#include "strider/core/geometry.hpp"
#include "strider/core/rng.hpp"
#include "strider/hal/clock.hpp"
#include "strider/hal/imu.hpp"
#include "strider/hal/laser_scanner.hpp"
#include "strider/hal/rgbd_camera.hpp"
#include "strider/hal/sim/sim_body.hpp"
#include "strider/hal/sim/sim_cost.hpp"
#include "strider/hal/sim/sim_render.hpp"
#include "strider/hal/sim/sim_world.hpp"
#include "strider/hal/spinning_lidar.hpp"

namespace strider::hal::sim {

// Range noise: sigma_near up to near_limit metres, sigma_far beyond; returns whose incidence is
// more grazing than grazing_deg (angle from the surface normal) are lost.
struct RangeNoise {
  double sigma_near = 0.01;
  double sigma_far = 0.03;
  double near_limit = 10.0;
  double grazing_deg = 85.0;
};

class SensorFaults {
 public:
  void set_dropout(bool on) { dropout_.store(on, std::memory_order_relaxed); }
  void set_corrupt(bool on) { corrupt_.store(on, std::memory_order_relaxed); }
  [[nodiscard]] bool dropout() const { return dropout_.load(std::memory_order_relaxed); }
  [[nodiscard]] bool corrupt() const { return corrupt_.load(std::memory_order_relaxed); }

 private:
  std::atomic<bool> dropout_{false};
  std::atomic<bool> corrupt_{false};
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
  // Precomputes the rays and, for a scan plane containing the vertical (a coronal scanner), the
  // two columns they fall into.
  [[nodiscard]] bool init(core::Arena& arena);
  [[nodiscard]] const LaserScannerInfo& info() const override { return cfg_.info; }
  [[nodiscard]] core::Status read_scan(LaserScan& scan) override;
  [[nodiscard]] std::uint64_t skipped_scans() const { return skipped_; }
  [[nodiscard]] bool vertical_fan() const { return fan_; }
  SensorFaults& faults() { return faults_; }
  void set_cost(SimCost* meter) { cost_ = meter; }  // the render time, when given
  // Casts one scan at the body pose into `ranges` (noise-free when `noise` is false).
  void simulate(const core::Pose2& body, float* ranges, float* intensities, bool noise);
  // Casts the scan whose step 0 is at first_beam as the mirror sweeps it: beam i from the body
  // at first_beam + i * time_increment, moved from `body` (its state at `now`) at its speed
  // and turn rate. A vertical fan casts at the sweep's middle (its rays share one pose).
  void simulate_sweep(const BodyState& body, core::TimeNs now, core::TimeNs first_beam,
                      float* ranges, float* intensities, bool noise);

 private:
  void finish_beam(std::uint32_t i, const Hit& h, const core::Vec3& dir, float* ranges,
                   float* intensities, bool noise);
  SimScannerConfig cfg_;
  const Clock& clock_;
  const SimWorld& world_;
  const SimBody& body_;
  core::Rng rng_;
  CastScratch scratch_;
  core::FixedVector<core::Vec3> dirs_;      // per ray, body frame
  core::FixedVector<std::uint32_t> order_;  // rays grouped: + column, - column, vertical
  core::FixedVector<double> slopes_;        // per grouped ray
  core::FixedVector<Hit> hits_;
  std::size_t n_plus_ = 0, n_minus_ = 0;
  double ex_ = 0, ey_ = 0;  // the fan's horizontal direction, body frame
  bool fan_ = false;
  double cos_grazing_ = 0.0;
  SimCost* cost_ = nullptr;
  SensorFaults faults_;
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
  // The direction of rotation: counter-clockwise from above (false), or clockwise as a
  // VLP-16 or C16 turns (the wire-level simulation's packets need the real order).
  bool clockwise = false;
};

class SimSpinningLidar final : public SpinningLidar {
 public:
  SimSpinningLidar(const SimSpinningLidarConfig& cfg, const Clock& clock, const SimWorld& world,
                   const SimBody& body);
  [[nodiscard]] bool init(core::Arena& arena);
  [[nodiscard]] const SpinningLidarInfo& info() const override { return info_; }
  [[nodiscard]] core::Status read(LidarBatch& batch) override;
  SensorFaults& faults() { return faults_; }
  void set_cost(SimCost* meter) { cost_ = meter; }  // the render time, when given

 private:
  SimSpinningLidarConfig cfg_;
  SpinningLidarInfo info_{};
  const Clock& clock_;
  const SimWorld& world_;
  const SimBody& body_;
  core::Rng rng_;
  CastScratch scratch_;
  core::FixedVector<double> slopes_;  // tan(elevation) per channel
  core::FixedVector<double> cos_el_;
  core::FixedVector<double> sin_el_;
  core::FixedVector<double> cos_az_;  // per firing of a revolution
  core::FixedVector<double> sin_az_;
  core::FixedVector<Hit> hits_;
  bool level_ = true;  // the spin axis is vertical: one column per firing
  double cos_grazing_ = 0.0;
  SimCost* cost_ = nullptr;
  SensorFaults faults_;
  std::int64_t next_firing_ = 0;
  std::uint32_t firings_per_rev_ = 0;
  core::TimeNs firing_period_ = 0;
};

struct SimRgbdConfig {
  CameraIntrinsics intrinsics{};
  float rate_hz = 30.0F;
  float range_min = 0.1F;
  float range_max = 10.0F;
  double depth_noise_k = 0.001;  // sigma = k * z^2 (m)
  core::Pose3 mount{};           // camera body (x forward, y left, z up) in the robot frame
  std::uint64_t seed = 3;
};

class SimRgbdCamera final : public RgbdCamera {
 public:
  SimRgbdCamera(const SimRgbdConfig& cfg, const Clock& clock, const SimWorld& world,
                const SimBody& body);
  // Allocates the z-buffer, the noise table and the shaded colour of every face.
  [[nodiscard]] bool init(core::Arena& arena);
  [[nodiscard]] const CameraIntrinsics& intrinsics() const override { return cfg_.intrinsics; }
  [[nodiscard]] core::Status read_frame(RgbdFrame& frame) override;
  SensorFaults& faults() { return faults_; }
  void set_cost(SimCost* meter) { cost_ = meter; }  // the render time, when given
  // Renders one frame at the body pose (the work read_frame does when a frame is due).
  void render(const core::Pose2& body, RgbdFrame& frame);

 private:
  static constexpr std::size_t kNoiseTable = 16384;
  static constexpr std::size_t kLightLevels = 32;  // illumination steps of the colour table
  SimRgbdConfig cfg_;
  const Clock& clock_;
  const SimWorld& world_;
  const SimBody& body_;
  core::Rng rng_;
  DepthRenderer renderer_;
  core::FixedVector<float> noise_;           // standard normal samples
  core::FixedVector<std::uint32_t> colour_;  // packed BGR per face id (+1 "nothing") and light
  core::FixedVector<std::uint16_t> light_;   // per column of the current row: light level
  SimCost* cost_ = nullptr;
  SensorFaults faults_;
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
  SensorFaults& faults() { return faults_; }

 private:
  SimImuConfig cfg_;
  const Clock& clock_;
  const SimBody& body_;
  core::Rng rng_;
  SensorFaults faults_;
  core::TimeNs period_;
  std::int64_t next_index_;  // sample k is taken at k * period_
};

}  // namespace strider::hal::sim
