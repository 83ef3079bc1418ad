#pragma once
// A cheap per-frame summary of an RGB-D depth image: the nearest valid depth in the central
// window (a forward obstacle cue) and the share of pixels with depth (a sensor-health cue).
#include "strider/hal/rgbd_camera.hpp"

namespace strider::perception {

struct DepthSummary {
  float nearest_center_m = 0.0F;  // 0 when the window has no valid depth
  float valid_fraction = 0.0F;
};

// window: the central fraction of the image in each axis (0, 1].
DepthSummary summarize_depth(const hal::RgbdFrame& frame, const hal::CameraIntrinsics& k,
                             float window = 0.25F);

}  // namespace strider::perception
