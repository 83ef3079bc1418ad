#pragma once
// Recent robot poses, so every point is registered with the pose at its own timestamp (a
// sweep is de-skewed, not moved by one pose). Linear in x, y and yaw between samples; a
// short linear extrapolation past the newest sample; beyond that the end pose, counted.
#include <cstddef>
#include <cstdint>

#include "strider/core/arena.hpp"
#include "strider/core/geometry.hpp"
#include "strider/core/time.hpp"
#include "strider/perception/params.hpp"

namespace strider::perception {

class PoseHistory {
 public:
  static constexpr core::TimeNs kMaxExtrapolation = 100'000'000;  // 100 ms

  [[nodiscard]] bool init(core::Arena& arena, std::size_t capacity) {
    cap_ = capacity;
    stamps_ = arena.allocate<core::TimeNs>(capacity);
    poses_ = arena.allocate<core::Pose2>(capacity);
    return capacity >= 2 && stamps_ != nullptr && poses_ != nullptr;
  }
  // Samples must come in time order; repeats and older ones are ignored.
  void push(core::TimeNs stamp, const core::Pose2& pose);
  // The pose at time t (size() > 0 required).
  [[nodiscard]] core::Pose2 at(core::TimeNs t) const;
  [[nodiscard]] std::size_t size() const { return size_; }
  [[nodiscard]] core::TimeNs newest_stamp() const { return stamps_[index(size_ - 1)]; }
  [[nodiscard]] std::uint64_t extrapolated() const { return extrapolated_; }
  [[nodiscard]] std::uint64_t clamped() const { return clamped_; }

 private:
  [[nodiscard]] std::size_t index(std::size_t k) const { return (first_ + k) % cap_; }
  core::TimeNs* stamps_ = nullptr;
  core::Pose2* poses_ = nullptr;
  std::size_t cap_ = 0, first_ = 0, size_ = 0;
  mutable std::uint64_t extrapolated_ = 0;
  mutable std::uint64_t clamped_ = 0;
};

// Keeps a scan only when the robot moved enough since the last kept one (MotionGate), so a
// robot standing still does not flush the point ring with copies of the same view.
class ScanGate {
 public:
  explicit ScanGate(const MotionGate& g = {}) : gate_(g) {}
  void configure(const MotionGate& g) { gate_ = g; }
  bool accept(const core::Pose2& pose);
  [[nodiscard]] std::uint64_t accepted() const { return accepted_; }
  [[nodiscard]] std::uint64_t rejected() const { return rejected_; }

 private:
  MotionGate gate_;
  core::Pose2 last_{};
  bool have_last_ = false;
  std::uint64_t accepted_ = 0, rejected_ = 0;
};

// The same for a camera's views, on its full 3D pose (a tilting mount turns it without the
// base moving): a frame is kept when the camera moved or turned enough since the last kept
// one, or when `refresh` has passed since then (what changes in a scene seen from one place
// is seen at that rate). Non-positive refresh: motion alone decides.
class ViewGate {
 public:
  void configure(const MotionGate& g, core::TimeNs refresh) {
    gate_ = g;
    refresh_ = refresh;
  }
  bool accept(const core::Pose3& camera, core::TimeNs stamp);
  [[nodiscard]] std::uint64_t accepted() const { return accepted_; }
  [[nodiscard]] std::uint64_t rejected() const { return rejected_; }

 private:
  MotionGate gate_{};
  core::TimeNs refresh_ = 0;
  core::Pose3 last_{};
  core::TimeNs last_stamp_ = 0;
  bool have_last_ = false;
  std::uint64_t accepted_ = 0, rejected_ = 0;
};

}  // namespace strider::perception
