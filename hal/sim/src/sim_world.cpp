#include "strider/hal/sim/sim_world.hpp"

#include <cmath>

namespace strider::hal::sim {

bool SimWorld::init(core::Arena& arena, std::size_t max_walls) {
  return walls_.init(arena, max_walls);
}

double SimWorld::cast(const core::Vec3& o, const core::Vec3& d, double max_range) const {
  double best = max_range;
  bool hit = false;
  // Floor at z = 0 and the ceiling.
  if (d.z < -1e-12) {
    const double s = -o.z / d.z;
    if (s > 0.0 && s < best) {
      best = s;
      hit = true;
    }
  } else if (ceiling_ > 0.0 && d.z > 1e-12) {
    const double s = (ceiling_ - o.z) / d.z;
    if (s > 0.0 && s < best) {
      best = s;
      hit = true;
    }
  }
  // Vertical wall faces: solve o.xy + s d.xy = a + u (b - a), 0 <= u <= 1, s > 0.
  for (const Wall& w : walls_) {
    const double ex = w.bx - w.ax, ey = w.by - w.ay;
    const double den = d.x * ey - d.y * ex;
    if (std::fabs(den) < 1e-12) continue;  // parallel to the face
    const double qx = w.ax - o.x, qy = w.ay - o.y;
    const double s = (qx * ey - qy * ex) / den;
    if (s <= 0.0 || s >= best) continue;
    const double u = (qx * d.y - qy * d.x) / den;
    if (u < 0.0 || u > 1.0) continue;
    const double z = o.z + s * d.z;
    if (z < 0.0 || z > w.height) continue;
    best = s;
    hit = true;
  }
  return hit ? best : -1.0;
}

}  // namespace strider::hal::sim
