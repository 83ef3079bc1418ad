#pragma once
// The simulated robot's physics: the CiA 402 drives on the simulated CAN bus turn the wheels,
// skid-steer kinematics move the body, collisions with the world's solids stop it (and are
// counted against ground truth), and a simulated pose estimator reports the pose with
// configurable odometry drift and noise. The same errors act on the body itself: the wheels'
// true radius differs from the configured one by the scale error and the body slips in yaw by
// the drift's random walk, so the encoders and the gyro disagree the way a real skid-steer
// base's do, and an estimator fed by them drifts. Stepped at a fixed period by the SimClock in
// lockstep, or by its own thread on the host clock in real-time mode.
#include <atomic>
#include <cstdint>

#include "strider/core/arena.hpp"
#include "strider/core/fixed_vector.hpp"
#include "strider/core/rng.hpp"
#include "strider/core/seqlock.hpp"
#include "strider/hal/gpio.hpp"
#include "strider/hal/pose_source.hpp"
#include "strider/hal/sim/sim_body.hpp"
#include "strider/hal/sim/sim_can.hpp"
#include "strider/hal/sim/sim_cia402.hpp"
#include "strider/hal/sim/sim_clock.hpp"
#include "strider/hal/sim/sim_cost.hpp"
#include "strider/hal/sim/sim_odrive.hpp"
#include "strider/hal/sim/sim_world.hpp"

namespace strider::hal::sim {

struct OdometryErrors {
  double scale_error = 0.0;  // fraction of distance (wheel radius error)
  double yaw_drift = 0.0;    // rad per sqrt(m) random walk of heading error
  double xy_noise = 0.0;     // m, white noise on each reported pose
  double yaw_noise = 0.0;    // rad
};

struct PlantWheel {
  SimDriveConfig drive{};       // node id, time constants (also used by an ODrive axis)
  bool odrive = false;          // an ODrive axis instead of a CiA 402 drive
  double counts_per_rad = 1.0;  // the controller's native velocity unit per wheel rad/s
  int direction = 1;
  bool left = true;
};

struct PlantConfig {
  double wheel_radius = 0.11;
  double effective_track = 0.6;                  // track width x skid multiplier
  double half_length = 0.32, half_width = 0.25;  // collision footprint
  double collision_height = 0.5;                 // solids starting above this pass over the robot
  core::TimeNs step = core::from_ms(1);
  std::size_t trajectory_capacity = 4096;
  std::size_t truth_capacity = 8192;  // true poses sampled every kTruthPeriod (scoring)
  std::size_t collision_capacity = 64;
  OdometryErrors odometry{};
  std::uint64_t seed = 5;
};

struct CollisionEvent {
  core::TimeNs at = 0;
  double x = 0, y = 0;
  Surface kind = Surface::kNone;
  std::uint16_t item = 0;
};

struct TrajectoryPoint {
  core::TimeNs at = 0;
  core::Pose2 pose{};
};

// The estimator's view of the pose (sim backend of hal::PoseSource). The plant publishes each
// estimate (noise included) once; readers on any thread load it.
class SimPoseSource final : public PoseSource {
 public:
  [[nodiscard]] core::Status read(PoseEstimate& out) override;
  void publish(const PoseEstimate& e) { state_.store(e); }

 private:
  core::SeqLock<PoseEstimate> state_;
};

class SimPlant final : public SimClock::Stepper {
 public:
  static constexpr std::size_t kMaxWheels = 8;
  static constexpr core::TimeNs kTruthPeriod = 50'000'000;  // 20 Hz true-pose samples

  [[nodiscard]] bool init(core::Arena& arena, const PlantConfig& cfg, const PlantWheel* wheels,
                          std::size_t wheel_count, const SimWorld& world, SimBody& body,
                          SimCanNetwork& network, std::size_t rx_queue, const GpioOutput& enable);
  // One physics step at `now` (a fixed period after the previous one).
  void step(core::TimeNs now) override;
  void set_cost(SimCost* meter) { cost_ = meter; }  // the step's host time, when given
  // Called at the start of every step (the mission's fault schedule hooks in here).
  void set_step_hook(void (*fn)(void*, core::TimeNs), void* ctx) {
    hook_ = fn;
    hook_ctx_ = ctx;
  }

  SimPoseSource& pose_source() { return pose_source_; }
  // The estimate jumps by (dx, dy, dyaw): a relocalisation error, as a fault.
  void jump_estimate(double dx, double dy, double dyaw);
  // The body itself is carried to `to` (a kidnapping, as a fault): the wheels and the gyro
  // see nothing of it, the robot's own scans do. Applied at the next step.
  void kidnap(const core::Pose2& to);
  SimMotorController& drive(std::size_t i) { return *drives_[i]; }
  [[nodiscard]] std::size_t wheel_count() const { return count_; }
  // Index of the drive with this node id, or -1.
  [[nodiscard]] int drive_index(std::uint8_t node) const;

  [[nodiscard]] double distance() const { return distance_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::uint64_t collisions() const { return collisions_; }
  [[nodiscard]] const core::FixedVector<CollisionEvent>& collision_events() const {
    return collision_log_;
  }
  [[nodiscard]] const core::FixedVector<TrajectoryPoint>& trajectory() const { return trajectory_; }
  [[nodiscard]] std::uint64_t trajectory_dropped() const { return trajectory_dropped_; }
  // The true pose every kTruthPeriod, for scoring an estimator (never for the robot).
  [[nodiscard]] const core::FixedVector<TrajectoryPoint>& truth_samples() const { return truth_; }

 private:
  SimCost* cost_ = nullptr;
  PlantConfig cfg_{};
  const SimWorld* world_ = nullptr;
  SimBody* body_ = nullptr;
  const GpioOutput* enable_ = nullptr;
  SimCia402Drive cia402_[kMaxWheels];
  SimOdriveAxis odrive_[kMaxWheels];
  SimMotorController* drives_[kMaxWheels] = {};
  PlantWheel wheels_[kMaxWheels];
  std::size_t count_ = 0;
  SimPoseSource pose_source_;
  core::Rng rng_{1};
  core::Pose2 estimate_{};
  double yaw_error_ = 0.0;
  double slip_rate_ = 0.0;  // rad/s the body turns beyond what the wheels say
  double pending_jump_[3] = {0, 0, 0};
  std::atomic<bool> jump_requested_{false};
  core::Pose2 pending_kidnap_{};
  std::atomic<bool> kidnap_requested_{false};
  core::TimeNs last_ = -1;
  bool touching_ = false;
  std::uint64_t collisions_ = 0;
  std::atomic<double> distance_{0.0};
  core::FixedVector<CollisionEvent> collision_log_;
  core::FixedVector<TrajectoryPoint> trajectory_;
  std::uint64_t trajectory_dropped_ = 0;
  core::FixedVector<TrajectoryPoint> truth_;
  void (*hook_)(void*, core::TimeNs) = nullptr;
  void* hook_ctx_ = nullptr;
};

}  // namespace strider::hal::sim
