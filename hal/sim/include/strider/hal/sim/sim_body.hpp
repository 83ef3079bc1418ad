#pragma once
// The simulated robot's true state, written by the plant and read by the simulated sensors
// (possibly from other threads in real-time mode, hence the sequence lock).
#include "strider/core/geometry.hpp"
#include "strider/core/seqlock.hpp"
#include "strider/core/time.hpp"

namespace strider::hal::sim {

struct BodyState {
  core::Pose2 pose{};
  double speed = 0.0;     // m/s along the body x axis
  double yaw_rate = 0.0;  // rad/s
  double accel = 0.0;     // m/s^2 along x
  core::TimeNs stamp = 0;
};

class SimBody {
 public:
  SimBody() = default;
  explicit SimBody(const core::Pose2& p) { set_pose(p); }
  [[nodiscard]] BodyState state() const { return state_.load(); }
  [[nodiscard]] core::Pose2 pose() const { return state_.load().pose; }
  void set(const BodyState& s) { state_.store(s); }
  void set_pose(const core::Pose2& p) {
    BodyState s = state_.load();
    s.pose = p;
    state_.store(s);
  }

 private:
  core::SeqLock<BodyState> state_;
};

}  // namespace strider::hal::sim
