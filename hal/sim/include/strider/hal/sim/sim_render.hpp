#pragma once
// Z-buffer rasteriser for the simulated RGB-D camera. The world is planes and boxes, so each
// visible box face is clipped, projected and scan-converted with inverse depth interpolated
// linearly in the image (exact for planes under perspective); the floor and the ceiling fill
// the buffer first in closed form. Output: inverse depth and a face id per pixel.
#include <cstdint>

#include "strider/core/arena.hpp"
#include "strider/core/fixed_vector.hpp"
#include "strider/core/geometry.hpp"
#include "strider/hal/rgbd_camera.hpp"
#include "strider/hal/sim/sim_world.hpp"

namespace strider::hal::sim {

class DepthRenderer {
 public:
  [[nodiscard]] bool init(core::Arena& arena, const CameraIntrinsics& k, const SimWorld& world);
  // world_from_cam: the camera body frame (x forward, y left, z up) in the world.
  void render(const core::Pose3& world_from_cam);

  [[nodiscard]] const float* inverse_depth() const { return inv_.data(); }
  [[nodiscard]] const std::uint32_t* faces() const { return face_.data(); }
  // Face ids: solid * 6 + side (0 -x, 1 +x, 2 -y, 3 +y, 4 top, 5 bottom); then floor, ceiling
  // and "nothing" (open sky) last, so a colour table indexed by face needs no test.
  [[nodiscard]] std::uint32_t floor_face() const { return floor_face_; }
  [[nodiscard]] std::uint32_t no_face() const { return floor_face_ + 2; }
  [[nodiscard]] std::uint32_t face_count() const { return floor_face_ + 3; }
  // Unit outward normal of a face in the world frame.
  [[nodiscard]] core::Vec3 face_normal(std::uint32_t face) const;

 private:
  struct Plane {
    double a, b, c;  // inverse depth = a * u + b * v + c at pixel centre (u, v)
  };
  Plane plane_in_image(const core::Vec3& n_o, double d_o) const;
  void fill_polygon(const double* px, const double* py, int n, const Plane& p, std::uint32_t id);

  CameraIntrinsics k_{};
  const SimWorld* world_ = nullptr;
  core::FixedVector<float> inv_;
  core::FixedVector<std::uint32_t> face_;
  std::uint32_t floor_face_ = 0;
};

}  // namespace strider::hal::sim
