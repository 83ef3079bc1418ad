#include <cmath>

#include "strider/nav/messages.hpp"

namespace strider::nav {

void apply_semantic(const SemanticSnapshot& s, bool climbs_stairs, Costmap& map) {
  map.clear_semantic();
  const double res = map.resolution();
  for (std::size_t k = 0; k < s.count; ++k) {
    const SemanticItem& it = s.items[k];
    if (it.stairs != 0 && climbs_stairs) continue;
    const std::uint8_t v = it.stairs != 0 ? kSemanticLethal : kSemanticPassable;
    // Stairs grow by a margin; a door stays its own opening.
    const double hl = 0.5 * it.length + (it.stairs != 0 ? 0.1 : 0.0);
    const double hw = 0.5 * it.width + (it.stairs != 0 ? 0.1 : 0.0);
    const double c = std::cos(it.yaw), sn = std::sin(it.yaw);
    const double r = std::hypot(hl, hw);
    for (int gy = map.cell_y(it.y - r); gy <= map.cell_y(it.y + r); ++gy) {
      for (int gx = map.cell_x(it.x - r); gx <= map.cell_x(it.x + r); ++gx) {
        const double dx = map.world_x(gx) - it.x, dy = map.world_y(gy) - it.y;
        if (std::fabs(c * dx + sn * dy) <= hl + 0.5 * res &&
            std::fabs(-sn * dx + c * dy) <= hw + 0.5 * res) {
          map.set_semantic(gx, gy, v);
        }
      }
    }
  }
}

}  // namespace strider::nav
