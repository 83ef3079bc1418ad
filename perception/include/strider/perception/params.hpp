#pragma once
// Parameters of the streaming LIDAR architecture (validated by the app's config loader).
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace strider::perception {

struct GridExtent {
  double min[3] = {0, 0, 0};
  double max[3] = {0, 0, 0};
  double voxel = 0.1;  // m
  [[nodiscard]] std::uint64_t cells(int axis) const {
    return static_cast<std::uint64_t>(std::llround((max[axis] - min[axis]) / voxel));
  }
  [[nodiscard]] std::uint64_t total_cells() const { return cells(0) * cells(1) * cells(2); }
};

struct PointRingParams {
  double seconds = 180.0;
  std::uint32_t points_per_scan = 1080;
  double scans_per_second = 40.0;
  [[nodiscard]] std::size_t capacity() const {
    return static_cast<std::size_t>(std::llround(seconds * scans_per_second * points_per_scan));
  }
};

struct StreamingParams {
  PointRingParams point_ring{};
  GridExtent static_grid{{-200, -200, -5}, {200, 200, 5}, 0.5};
  GridExtent rolling_grid{{0, -4, -0.05}, {8, 4, 1.45}, 0.1};
  double alpha = 0.75;         // share of the rolling grid kept on a roll
  double chunk_overlap = 2.0;  // m between chunk centres (t_olap)
};

}  // namespace strider::perception
