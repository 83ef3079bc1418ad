#pragma once
// The simulated building as the HAL's sensors see it: the floor (z = 0), an optional ceiling and
// a set of solids (z-extruded oriented boxes) built from a WorldSpec: wall pieces around door
// openings and recess pockets, stair steps and clutter boxes. A uniform 2D grid over the solids
// makes ray casting cost what a ray crosses, not what the world holds.
//
// Casting works on columns: rays that share an origin and a horizontal direction (the 16
// channels of one spinning-lidar firing, the halves of a coronal scan fan) walk the grid once.
#include <cstddef>
#include <cstdint>
#include <span>

#include "strider/core/arena.hpp"
#include "strider/core/fixed_vector.hpp"
#include "strider/core/geometry.hpp"
#include "strider/hal/sim/world_spec.hpp"

namespace strider::hal::sim {

enum class Surface : std::uint8_t {
  kNone,
  kFloor,
  kCeiling,
  kWall,
  kDoorFrame,
  kRecess,
  kStair,
  kBox
};

// A z-extruded oriented box: centre (cx, cy), yaw as (c, s), half extents (hx, hy), z0..z1.
struct Solid {
  double cx = 0, cy = 0, c = 1, s = 0, hx = 0, hy = 0, z0 = 0, z1 = 0;
  Surface kind = Surface::kWall;
  std::uint16_t item = 0;  // index of the world-file entry it was built from
};

struct Hit {
  double range = -1.0;  // along the ray, m; negative when nothing within range
  core::Vec3 normal{};  // unit surface normal facing the ray
  Surface kind = Surface::kNone;
  std::uint16_t item = 0;
  [[nodiscard]] bool valid() const { return range >= 0.0; }
};

// Per-caller scratch for casting (each sensor owns one; the world stays const and shareable).
struct CastScratch {
  core::FixedVector<std::uint32_t> mailbox;  // per solid: the stamp of the last column testing it
  core::FixedVector<double> best_h;          // per ray of a column
  core::FixedVector<double> max_h;
  core::FixedVector<std::uint8_t> open;
  std::uint32_t stamp = 0;
  [[nodiscard]] bool init(core::Arena& arena, std::size_t solids, std::size_t max_rays);
};

class SimWorld {
 public:
  // Builds the solids and the grid from the spec (validated first); false on a spec error or
  // when the arena is too small.
  [[nodiscard]] bool init(core::Arena& arena, const WorldSpec& spec, SpecError* error = nullptr);

  // Casts a column of rays from `origin` along the horizontal unit direction (ux, uy); ray i
  // rises slopes[i] metres per metre of horizontal travel. out[i] receives each ray's hit.
  void cast_column(const core::Vec3& origin, double ux, double uy, std::span<const double> slopes,
                   double max_range, std::span<Hit> out, CastScratch& scratch) const;

  // One ray along any unit direction.
  [[nodiscard]] Hit cast(const core::Vec3& origin, const core::Vec3& dir, double max_range,
                         CastScratch& scratch) const;

  // True when the footprint overlaps a solid whose bottom is below `height`; `item` gets the
  // first such solid's index.
  [[nodiscard]] bool collides(const Footprint& f, double height,
                              std::size_t* solid = nullptr) const;

  [[nodiscard]] std::size_t solid_count() const { return solids_.size(); }
  [[nodiscard]] const Solid& solid(std::size_t i) const { return solids_[i]; }
  [[nodiscard]] double ceiling() const { return ceiling_; }
  [[nodiscard]] double min_x() const { return x0_; }
  [[nodiscard]] double min_y() const { return y0_; }
  [[nodiscard]] double max_x() const { return x0_ + cell_ * nx_; }
  [[nodiscard]] double max_y() const { return y0_ + cell_ * ny_; }

 private:
  [[nodiscard]] std::size_t cell(int i, int j) const {
    return static_cast<std::size_t>(j) * static_cast<std::size_t>(nx_) +
           static_cast<std::size_t>(i);
  }
  void vertical(const core::Vec3& origin, double dz, double max_range, Hit& out) const;

  core::FixedVector<Solid> solids_;
  core::FixedVector<std::uint32_t> cell_start_;  // CSR over cells: solids in cell k are
  core::FixedVector<std::uint32_t> cell_items_;  // cell_items_[cell_start_[k] .. [k+1])
  double ceiling_ = -1.0;
  double x0_ = 0, y0_ = 0, cell_ = 1.0;
  int nx_ = 0, ny_ = 0;
};

}  // namespace strider::hal::sim
