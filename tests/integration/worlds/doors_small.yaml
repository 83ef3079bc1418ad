# A short corridor for the end-to-end structure test (tests/integration/test_run.cpp): two
# doors on opposite walls, a door-sized recess that is not a door, and a flight of six steps
# in a side bay. Format: docs/worlds.md.
name: doors-small
ceiling: 2.6
walls:
  - {a: [0, -1.5], b: [11, -1.5], height: 2.6, thickness: 0.15}
  - {a: [0, 1.5], b: [11, 1.5], height: 2.6, thickness: 0.15}
  - {a: [0, -1.5], b: [0, 1.5], height: 2.6, thickness: 0.15}
  - {a: [11, -1.5], b: [11, 1.5], height: 2.6, thickness: 0.15}
doors:
  - {center: [3.0, 1.5], yaw: 0.0, width: 0.9, height: 2.1}
  - {center: [5.5, -1.5], yaw: 0.0, width: 1.0, height: 2.1}
recesses:
  - {center: [7.5, 1.5], yaw: 3.1415927, width: 0.9, depth: 0.2, height: 2.1}
stairs:
  - {base: [8.2, -0.7], yaw: 0.0, steps: 6, rise: 0.17, run: 0.28, width: 0.9}
robot:
  start: {x: 0.8, y: 0.3, yaw: 0.0}
  route: [[7.6, 0.5]]
  goals: [[7.6, 0.5]]
