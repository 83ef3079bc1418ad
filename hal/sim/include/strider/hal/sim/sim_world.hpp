#pragma once
// The simulated building as the HAL's sensors see it. This is the minimal world of the
// foundation (a floor, an optional ceiling and wall slabs); the simulation issue extends it.
#include <cstddef>

#include "strider/core/arena.hpp"
#include "strider/core/fixed_vector.hpp"
#include "strider/core/geometry.hpp"

namespace strider::hal::sim {

struct Wall {
  double ax, ay, bx, by;  // face from a to b, m
  double height;          // m above the floor
  double thickness;       // m (metadata for now; the face is cast as a plane)
};

class SimWorld {
 public:
  [[nodiscard]] bool init(core::Arena& arena, std::size_t max_walls);
  [[nodiscard]] bool add_wall(const Wall& w) { return walls_.push_back(w); }
  void set_ceiling(double height) { ceiling_ = height; }

  // Distance along the unit direction `dir` from `origin` to the first surface, or a negative
  // value when nothing is hit within max_range.
  [[nodiscard]] double cast(const core::Vec3& origin, const core::Vec3& dir,
                            double max_range) const;

  [[nodiscard]] std::size_t wall_count() const { return walls_.size(); }
  [[nodiscard]] const Wall& wall(std::size_t i) const { return walls_[i]; }
  [[nodiscard]] double ceiling() const { return ceiling_; }

 private:
  core::FixedVector<Wall> walls_;
  double ceiling_ = -1.0;  // none
};

// Where the simulated robot is. Stationary in the foundation; the simulation issue moves it.
struct SimBody {
  core::Pose2 pose{};
};

}  // namespace strider::hal::sim
