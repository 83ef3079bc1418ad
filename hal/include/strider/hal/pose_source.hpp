#pragma once
// The robot's pose as its estimator reports it (odometry, later localization), in the map frame.
#include "strider/core/geometry.hpp"
#include "strider/core/status.hpp"
#include "strider/core/time.hpp"

namespace strider::hal {

struct PoseEstimate {
  core::Pose2 pose{};
  core::TimeNs stamp = 0;
};

class PoseSource {
 public:
  virtual ~PoseSource() = default;
  // The newest estimate; kNoData before the first one.
  [[nodiscard]] virtual core::Status read(PoseEstimate& out) = 0;
};

}  // namespace strider::hal
