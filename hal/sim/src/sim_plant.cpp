#include "strider/hal/sim/sim_plant.hpp"

#include <cmath>

namespace strider::hal::sim {

namespace {
constexpr double kTrajectoryStep = 0.2;   // m between recorded true poses
constexpr double kTrajectoryTurn = 0.25;  // rad between recorded true poses
constexpr double kSlipTau = 0.5;          // s, correlation time of the yaw slip
}  // namespace

core::Status SimPoseSource::read(PoseEstimate& out) {
  const PoseEstimate e = state_.load();
  if (e.stamp < 0) return core::Status::no_data();
  out = e;
  return core::Status::ok();
}

bool SimPlant::init(core::Arena& arena, const PlantConfig& cfg, const PlantWheel* wheels,
                    std::size_t wheel_count, const SimWorld& world, SimBody& body,
                    SimCanNetwork& network, std::size_t rx_queue, const GpioOutput& enable) {
  if (wheel_count == 0 || wheel_count > kMaxWheels) return false;
  cfg_ = cfg;
  world_ = &world;
  body_ = &body;
  enable_ = &enable;
  count_ = wheel_count;
  rng_ = core::Rng(cfg.seed);
  pose_source_.publish({body.pose(), -1});
  for (std::size_t i = 0; i < wheel_count; ++i) {
    wheels_[i] = wheels[i];
    SimCanBus* ep = network.attach(arena, rx_queue);
    if (ep == nullptr) return false;
    if (wheels[i].odrive) {
      SimOdriveConfig oc;
      oc.node_id = wheels[i].drive.node_id;
      oc.time_constant = wheels[i].drive.time_constant;
      odrive_[i].attach(oc, ep);
      drives_[i] = &odrive_[i];
    } else {
      cia402_[i].attach(wheels[i].drive, ep);
      drives_[i] = &cia402_[i];
    }
  }
  estimate_ = body.pose();
  return collision_log_.init(arena, cfg.collision_capacity) &&
         trajectory_.init(arena, cfg.trajectory_capacity) && truth_.init(arena, cfg.truth_capacity);
}

int SimPlant::drive_index(std::uint8_t node) const {
  for (std::size_t i = 0; i < count_; ++i) {
    if (wheels_[i].drive.node_id == node) return static_cast<int>(i);
  }
  return -1;
}

void SimPlant::jump_estimate(double dx, double dy, double dyaw) {
  pending_jump_[0] = dx;
  pending_jump_[1] = dy;
  pending_jump_[2] = dyaw;
  jump_requested_.store(true, std::memory_order_release);
}

void SimPlant::kidnap(const core::Pose2& to) {
  pending_kidnap_ = to;
  kidnap_requested_.store(true, std::memory_order_release);
}

void SimPlant::step(core::TimeNs now) {
  const SimCost::Scope cost(cost_, SimCost::kPlant);
  if (hook_ != nullptr) hook_(hook_ctx_, now);
  if (last_ < 0) {
    // Power-on: every drive boots and announces itself.
    for (std::size_t i = 0; i < count_; ++i) drives_[i]->power_on(now);
    last_ = now;
    pose_source_.publish({estimate_, now});
    (void)trajectory_.push_back({now, body_->pose()});
    (void)truth_.push_back({now, body_->pose()});
    return;
  }
  const double dt = core::to_seconds(now - last_);
  last_ = now;
  const bool power = enable_->last_written();
  double left = 0.0, right = 0.0;
  int nl = 0, nr = 0;
  for (std::size_t i = 0; i < count_; ++i) {
    drives_[i]->step(now, dt, power);
    const double w = wheels_[i].direction * drives_[i]->velocity() / wheels_[i].counts_per_rad;
    (wheels_[i].left ? left : right) += w;
    (wheels_[i].left ? nl : nr) += 1;
  }
  // The wheels' true radius: the configured one over (1 + scale error), so the encoders
  // over-report the distance by the scale error.
  const double radius = cfg_.wheel_radius / (1.0 + cfg_.odometry.scale_error);
  const double vl = nl > 0 ? left / nl * radius : 0.0;
  const double vr = nr > 0 ? right / nr * radius : 0.0;
  const double v = 0.5 * (vl + vr);
  double w = (vr - vl) / cfg_.effective_track;
  // Yaw slip the wheels do not see (the gyro does): a slowly varying turn rate (first order,
  // kSlipTau) whose integral is a random walk of yaw_drift rad per sqrt(m) rolled.
  if (dt > 0.0 && v != 0.0 && cfg_.odometry.yaw_drift > 0.0) {
    const double sigma = cfg_.odometry.yaw_drift * std::sqrt(std::fabs(v) / (2.0 * kSlipTau));
    slip_rate_ +=
        -slip_rate_ / kSlipTau * dt + sigma * std::sqrt(2.0 * dt / kSlipTau) * rng_.normal();
    w += slip_rate_;
  }

  BodyState s = body_->state();
  if (kidnap_requested_.exchange(false, std::memory_order_acq_rel)) {
    s.pose = pending_kidnap_;  // before the step's motion: the odometry sees no increment
    touching_ = false;
  }
  const double mid = s.pose.yaw + 0.5 * w * dt;
  core::Pose2 next{s.pose.x + v * dt * std::cos(mid), s.pose.y + v * dt * std::sin(mid),
                   s.pose.yaw + w * dt};
  next.yaw = std::remainder(next.yaw, 2.0 * M_PI);
  std::size_t hit = 0;
  const bool blocked =
      (v != 0.0 || w != 0.0) &&
      world_->collides({next.x, next.y, next.yaw, cfg_.half_length, cfg_.half_width},
                       cfg_.collision_height, &hit);
  if (blocked) {
    // Against ground truth: the robot does not pass through; the wheels slip.
    if (!touching_) {
      ++collisions_;
      const Solid& so = world_->solid(hit);
      (void)collision_log_.push_back({now, s.pose.x, s.pose.y, so.kind, so.item});
    }
    touching_ = true;
    next = s.pose;
  } else {
    touching_ = false;
  }
  const double moved = std::hypot(next.x - s.pose.x, next.y - s.pose.y);
  const double new_speed = blocked ? 0.0 : v;
  s.accel = dt > 0.0 ? (new_speed - s.speed) / dt : 0.0;
  s.speed = new_speed;
  s.yaw_rate = blocked ? 0.0 : w;
  const double dyaw = std::remainder(next.yaw - s.pose.yaw, 2.0 * M_PI);
  s.pose = next;
  s.stamp = now;
  body_->set(s);
  distance_.store(distance() + moved, std::memory_order_relaxed);

  // Odometry: the true increment, scaled and turned by the accumulated heading error.
  if (moved > 0.0) {
    yaw_error_ += rng_.normal() * cfg_.odometry.yaw_drift * std::sqrt(moved);
  }
  const double fwd = moved * (1.0 + cfg_.odometry.scale_error) * (v >= 0.0 ? 1.0 : -1.0);
  const double heading = estimate_.yaw + 0.5 * dyaw;
  estimate_.x += fwd * std::cos(heading);
  estimate_.y += fwd * std::sin(heading);
  estimate_.yaw = std::remainder(s.pose.yaw + yaw_error_, 2.0 * M_PI);
  if (jump_requested_.exchange(false, std::memory_order_acq_rel)) {
    estimate_.x += pending_jump_[0];
    estimate_.y += pending_jump_[1];
    yaw_error_ += pending_jump_[2];
    estimate_.yaw = std::remainder(s.pose.yaw + yaw_error_, 2.0 * M_PI);
  }
  core::Pose2 reported = estimate_;
  if (cfg_.odometry.xy_noise > 0.0 || cfg_.odometry.yaw_noise > 0.0) {
    reported.x += rng_.normal() * cfg_.odometry.xy_noise;
    reported.y += rng_.normal() * cfg_.odometry.xy_noise;
    reported.yaw += rng_.normal() * cfg_.odometry.yaw_noise;
  }
  pose_source_.publish({reported, now});

  if (now - truth_.back().at >= kTruthPeriod) (void)truth_.push_back({now, s.pose});
  const TrajectoryPoint& last = trajectory_.back();
  if (std::hypot(s.pose.x - last.pose.x, s.pose.y - last.pose.y) >= kTrajectoryStep ||
      std::fabs(std::remainder(s.pose.yaw - last.pose.yaw, 2.0 * M_PI)) >= kTrajectoryTurn) {
    if (!trajectory_.push_back({now, s.pose})) ++trajectory_dropped_;
  }
}

}  // namespace strider::hal::sim
