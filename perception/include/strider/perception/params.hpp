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

// A scan (or a spinning-lidar sweep) is kept only when the robot moved this much since the last
// one kept from the same sensor, so a robot standing still does not flush the ring.
struct MotionGate {
  double translation = 0.005;  // m
  double rotation = 0.0087;    // rad
};

struct PlaneParams {
  static constexpr int kRadii = 3;
  double radii[kRadii] = {0.15, 0.25, 0.40};  // m: neighbourhood half-widths of the fits
  std::uint32_t min_points = 6;               // fewer points in the neighbourhood: no fit
  double max_curvature = 0.04;   // lambda0 / trace above this: not planar (blobs, corners)
  double min_spread = 0.05;      // lambda1 / lambda2 below this: a line, not a plane
  double vertical_deg = 20.0;    // normal within this of horizontal: a vertical surface
  double horizontal_deg = 20.0;  // normal within this of vertical: a horizontal surface
  // The voxel's own points get a fit too (fine detail such as stair treads). A voxel is only
  // ten range-noise sigmas wide, so its flatness bound is looser than the neighbourhoods'.
  double voxel_max_curvature = 0.10;
  // ... and its spread bound is tighter: one scan line on a wall, widened by range noise, is a
  // ribbon (lambda1 / lambda2 ~ 0.1) whose flat direction is not the wall's.
  double voxel_min_spread = 0.25;
};

// Work per cycle for building a chunk, so the perception group keeps its period.
struct ChunkStep {
  std::uint64_t max_refill_points = 60'000;  // static-grid points looked at per cycle
  std::uint32_t max_fits = 1'500;            // voxel fits per cycle
};

struct StreamingParams {
  PointRingParams point_ring{};
  GridExtent static_grid{{-200, -200, -5}, {200, 200, 5}, 0.5};
  std::uint32_t static_nodes = 262'144;  // voxel-node pool of the static grid
  GridExtent rolling_grid{{0, -4, -0.05}, {8, 4, 1.45}, 0.1};
  std::uint32_t rolling_nodes = 32'768;  // node inventory of the rolling grid
  double alpha = 0.75;                   // share of the rolling grid kept on a roll
  double chunk_overlap = 2.0;            // m between chunk centres (t_olap)
  MotionGate scanner_gate{};
  MotionGate lidar_gate{0.05, 0.035};
  PlaneParams planes{};
  ChunkStep chunk_step{};
  // A robot that stood still this long (s) has scanned all it will from here: the chunks
  // queued ahead of it are built without waiting for it to drive on.
  double flush_after_still = 1.0;
};

}  // namespace strider::perception
