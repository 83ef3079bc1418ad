#include "strider/perception/map_feed.hpp"

namespace strider::perception {

void MapFeed::push(const ScanProjector& projector, const core::Vec3& origin) {
  const auto& pts = projector.points();
  for (std::size_t k = 0; k < pts.size(); ++k) {
    const WorldPoint& w = pts[k];
    const MapSample s{static_cast<float>(origin.x),
                      static_cast<float>(origin.y),
                      static_cast<float>(origin.z),
                      w.x,
                      w.y,
                      w.z,
                      static_cast<std::uint8_t>(k == 0 ? 1 : 0)};
    if (!ring.try_push(s)) {
      dropped.fetch_add(pts.size() - k, std::memory_order_relaxed);
      return;
    }
  }
  pushed.fetch_add(pts.size(), std::memory_order_relaxed);
}

void MapFeed::push_depth(const hal::RgbdFrame& frame, const hal::CameraIntrinsics& in,
                         const core::Pose3& world_from_camera, std::uint32_t stride,
                         float max_range) {
  const core::Vec3 o = world_from_camera.t;
  bool first = true;
  std::uint64_t n = 0;
  for (std::uint32_t v = stride / 2; v < in.height; v += stride) {
    for (std::uint32_t u = stride / 2; u < in.width; u += stride) {
      const std::uint16_t raw = frame.depth[static_cast<std::size_t>(v) * in.width + u];
      if (raw == 0) continue;
      const float z = static_cast<float>(raw) * in.depth_scale;
      if (z > max_range) continue;
      // Optical (x right, y down, z forward) to the camera body (x forward, y left, z up).
      const double xo = (static_cast<float>(u) - in.cx) * z / in.fx;
      const double yo = (static_cast<float>(v) - in.cy) * z / in.fy;
      const core::Vec3 w = world_from_camera.apply({z, -xo, -yo});
      const MapSample s{static_cast<float>(o.x),
                        static_cast<float>(o.y),
                        static_cast<float>(o.z),
                        static_cast<float>(w.x),
                        static_cast<float>(w.y),
                        static_cast<float>(w.z),
                        static_cast<std::uint8_t>(first ? 1 : 0)};
      if (!ring.try_push(s)) {
        dropped.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      first = false;
      ++n;
    }
  }
  pushed.fetch_add(n, std::memory_order_relaxed);
}

}  // namespace strider::perception
