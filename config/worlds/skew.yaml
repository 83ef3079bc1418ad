# Flights that do not run along the walls (yaw 0.6 and 2.3 rad in an axis-aligned room): the
# detector climbs a group of treads along its own slope as well as along the walls.
# Format: docs/worlds.md.
name: skew
ceiling: 3.5
walls:
  - {a: [0, 0], b: [16, 0], height: 3.5, thickness: 0.2}
  - {a: [16, 0], b: [16, 10], height: 3.5, thickness: 0.2}
  - {a: [16, 10], b: [0, 10], height: 3.5, thickness: 0.2}
  - {a: [0, 10], b: [0, 0], height: 3.5, thickness: 0.2}
doors:
  - {center: [8.0, 10.0], yaw: 0.0, width: 0.9, height: 2.1}
stairs:
  - {base: [6.0, 5.5], yaw: 0.6, steps: 7, rise: 0.17, run: 0.28, width: 1.2}
  - {base: [12.0, 6.5], yaw: 2.3, steps: 6, rise: 0.18, run: 0.30, width: 1.0}
robot:
  start: {x: 1.0, y: 3.0, yaw: 0.0}
  route: [[14.5, 3.0], [14.5, 8.5], [6.5, 8.6]]
  goals: [[6.5, 8.6]]
