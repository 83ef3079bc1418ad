#include "strider/perception/pose_history.hpp"

#include <algorithm>
#include <cmath>

namespace strider::perception {

namespace {

core::Pose2 lerp(const core::Pose2& a, const core::Pose2& b, double u) {
  return {a.x + (b.x - a.x) * u, a.y + (b.y - a.y) * u,
          core::wrap_angle(a.yaw + core::wrap_angle(b.yaw - a.yaw) * u)};
}

}  // namespace

void PoseHistory::push(core::TimeNs stamp, const core::Pose2& pose) {
  if (size_ > 0 && stamp <= newest_stamp()) return;
  if (size_ == cap_) {
    first_ = (first_ + 1) % cap_;
    --size_;
  }
  const std::size_t i = index(size_);
  stamps_[i] = stamp;
  poses_[i] = pose;
  ++size_;
}

core::Pose2 PoseHistory::at(core::TimeNs t) const {
  const std::size_t last = index(size_ - 1);
  if (size_ == 1) {
    if (t != stamps_[last]) ++clamped_;
    return poses_[last];
  }
  if (t >= stamps_[last]) {
    const std::size_t prev = index(size_ - 2);
    if (t - stamps_[last] > kMaxExtrapolation) {
      ++clamped_;
      return poses_[last];
    }
    if (t > stamps_[last]) ++extrapolated_;
    const double u =
        static_cast<double>(t - stamps_[prev]) / static_cast<double>(stamps_[last] - stamps_[prev]);
    return lerp(poses_[prev], poses_[last], u);
  }
  if (t <= stamps_[index(0)]) {
    if (t < stamps_[index(0)]) ++clamped_;
    return poses_[index(0)];
  }
  // Scans are recent: search from the newest end.
  std::size_t k = size_ - 1;
  while (k > 0 && stamps_[index(k - 1)] > t) --k;
  const std::size_t i0 = index(k - 1), i1 = index(k);
  const double u =
      static_cast<double>(t - stamps_[i0]) / static_cast<double>(stamps_[i1] - stamps_[i0]);
  return lerp(poses_[i0], poses_[i1], u);
}

bool ScanGate::accept(const core::Pose2& pose) {
  if (have_last_ && std::hypot(pose.x - last_.x, pose.y - last_.y) < gate_.translation &&
      std::fabs(core::wrap_angle(pose.yaw - last_.yaw)) < gate_.rotation) {
    ++rejected_;
    return false;
  }
  last_ = pose;
  have_last_ = true;
  ++accepted_;
  return true;
}

bool ViewGate::accept(const core::Pose3& camera, core::TimeNs stamp) {
  if (have_last_) {
    const double dx = camera.t.x - last_.t.x, dy = camera.t.y - last_.t.y,
                 dz = camera.t.z - last_.t.z;
    // The angle of the rotation between the two: trace(Ra^T Rb) = 1 + 2 cos(angle).
    double trace = 0.0;
    for (int k = 0; k < 9; ++k) trace += last_.r[k] * camera.r[k];
    const double turned = std::acos(std::clamp(0.5 * (trace - 1.0), -1.0, 1.0));
    const bool stale = refresh_ > 0 && stamp - last_stamp_ >= refresh_;
    if (!stale && std::sqrt(dx * dx + dy * dy + dz * dz) < gate_.translation &&
        turned < gate_.rotation) {
      ++rejected_;
      return false;
    }
  }
  last_ = camera;
  last_stamp_ = stamp;
  have_last_ = true;
  ++accepted_;
  return true;
}

}  // namespace strider::perception
