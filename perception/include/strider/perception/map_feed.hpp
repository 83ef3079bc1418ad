#pragma once
// Registered points for the occupancy mapper, from the perception group (scans, depth frames)
// to the planning group, through a preallocated single-producer ring. Full: the rest of the
// batch is dropped and counted (the maps catch up from the next scans).
#include <atomic>
#include <cstdint>

#include "strider/core/arena.hpp"
#include "strider/core/geometry.hpp"
#include "strider/core/spsc_ring.hpp"
#include "strider/hal/rgbd_camera.hpp"
#include "strider/perception/scan_projector.hpp"

namespace strider::perception {

// One registered point and the sensor origin it was seen from.
struct MapSample {
  float ox, oy, oz;
  float x, y, z;
  std::uint8_t sweep_start;  // the first point of a scan / frame: a new sweep
};

struct MapFeed {
  core::SpscRing<MapSample> ring;
  std::atomic<std::uint64_t> dropped{0};
  std::atomic<std::uint64_t> pushed{0};
  [[nodiscard]] bool init(core::Arena& arena, std::size_t capacity) {
    return ring.init(arena, capacity);
  }
  // A projected scan, seen from `origin`.
  void push(const ScanProjector& projector, const core::Vec3& origin);
  // A depth frame: every `stride`-th pixel, through the camera pose at the frame's time.
  void push_depth(const hal::RgbdFrame& frame, const hal::CameraIntrinsics& in,
                  const core::Pose3& world_from_camera, std::uint32_t stride, float max_range);
};

}  // namespace strider::perception
