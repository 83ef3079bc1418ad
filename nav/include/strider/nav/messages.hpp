#pragma once
// What the navigation stack takes and gives between rate groups: the semantic layer's doors and
// stairs (written by whoever detects them), and the planner's command for the control group.
// Small and trivially copyable: they travel through sequence locks.
#include <cstddef>
#include <cstdint>

#include "strider/core/time.hpp"
#include "strider/nav/command_limiter.hpp"
#include "strider/nav/costmap.hpp"

namespace strider::nav {

// Doors and stairs for the semantic layer, as the perception group last published them.
struct SemanticItem {
  float x, y, yaw, length, width;
  std::uint8_t stairs;  // 1 stairs, 0 a door
};
struct SemanticSnapshot {
  static constexpr std::size_t kMax = 48;
  std::uint32_t count = 0;
  std::uint32_t version = 0;
  SemanticItem items[kMax] = {};
};
// Writes the snapshot into the costmap's semantic layer (cleared first): stairs lethal, grown
// by 0.1 m, unless the robot climbs them; each door's opening passable.
void apply_semantic(const SemanticSnapshot& s, bool climbs_stairs, Costmap& map);

// The planner's command for the control group.
struct PlanCommand {
  VelocityCommand command{};
  core::TimeNs stamp = -1;
  std::uint8_t stop = 1;  // hold the robot (no goal in progress)
};

}  // namespace strider::nav
