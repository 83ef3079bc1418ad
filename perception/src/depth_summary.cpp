#include "strider/perception/depth_summary.hpp"

#include <cstdint>
#include <limits>

namespace strider::perception {

DepthSummary summarize_depth(const hal::RgbdFrame& frame, const hal::CameraIntrinsics& k,
                             float window) {
  DepthSummary out;
  const std::size_t n = static_cast<std::size_t>(k.width) * k.height;
  if (n == 0 || frame.depth.size() < n) return out;
  std::size_t valid = 0;
  for (std::size_t i = 0; i < n; ++i) valid += frame.depth[i] != 0 ? 1U : 0U;
  out.valid_fraction = static_cast<float>(valid) / static_cast<float>(n);

  const auto half_w = static_cast<std::uint32_t>(0.5F * window * static_cast<float>(k.width));
  const auto half_h = static_cast<std::uint32_t>(0.5F * window * static_cast<float>(k.height));
  std::uint16_t nearest = std::numeric_limits<std::uint16_t>::max();
  for (std::uint32_t v = k.height / 2 - half_h; v < k.height / 2 + half_h; ++v) {
    for (std::uint32_t u = k.width / 2 - half_w; u < k.width / 2 + half_w; ++u) {
      const std::uint16_t d = frame.depth[static_cast<std::size_t>(v) * k.width + u];
      if (d != 0 && d < nearest) nearest = d;
    }
  }
  if (nearest != std::numeric_limits<std::uint16_t>::max()) {
    out.nearest_center_m = static_cast<float>(nearest) * k.depth_scale;
  }
  return out;
}

}  // namespace strider::perception
