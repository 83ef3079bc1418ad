#pragma once
// The description of a simulated building, as a world file states it (docs/worlds.md).
// Built once at start-up into SimWorld's solids; kept for ground truth (eval, map.png).
#include <cstddef>
#include <string>
#include <vector>

namespace strider::hal::sim {

struct WallSpec {
  double a[2] = {0, 0}, b[2] = {0, 0};  // centre line, m
  double height = 2.6;
  double thickness = 0.15;
};

// A through-opening from the floor to `height` in every wall it overlaps; yaw runs along the wall.
struct DoorSpec {
  double center[2] = {0, 0};
  double yaw = 0.0;
  double width = 0.9;
  double height = 2.1;
};

// A door-like pocket `depth` deep in the wall face its yaw's left normal points to; no opening.
struct RecessSpec {
  double center[2] = {0, 0};
  double yaw = 0.0;
  double width = 0.9;
  double depth = 0.2;
  double height = 2.1;
};

// Ascending flight: step i is a solid box from i*run to (i+1)*run along yaw, from the floor to
// (i+1)*rise; base is the centre of the bottom edge of the first riser.
struct StairSpec {
  double base[2] = {0, 0};
  double yaw = 0.0;
  int steps = 8;
  double rise = 0.17;
  double run = 0.28;
  double width = 1.2;
};

struct BoxSpec {
  double center[3] = {0, 0, 0};
  double size[3] = {1, 1, 1};
  double yaw = 0.0;
};

struct WorldSpec {
  std::string name;
  double ceiling = -1.0;  // none when <= 0
  std::vector<WallSpec> walls;
  std::vector<DoorSpec> doors;
  std::vector<RecessSpec> recesses;
  std::vector<StairSpec> stairs;
  std::vector<BoxSpec> boxes;
};

// A geometry error: `key` is the item's path in the world file ("doors[2]"), `what` the
// expectation it breaks. Empty key means no error.
struct SpecError {
  std::string key;
  std::string what;
  [[nodiscard]] bool ok() const { return key.empty(); }
};

// Relations the schema cannot express: every door and recess lies on a wall (centre within half
// the thickness of its centre line, parallel, inside its length), recesses fit in their walls.
[[nodiscard]] SpecError validate(const WorldSpec& spec);

// An oriented box footprint in the plane (the robot, a collision query).
struct Footprint {
  double cx = 0, cy = 0, yaw = 0;
  double half_length = 0.3, half_width = 0.25;
};

}  // namespace strider::hal::sim
