# A stairwell: a lobby with two ascending flights of different rise, run and width, reached
# along a corridor with one door. The robot stays on the floor and passes in front of both.
# Format: docs/worlds.md.
name: stairwell
ceiling: 4.5
walls:
  - {a: [0, -1.5], b: [20, -1.5], height: 4.5, thickness: 0.2}
  - {a: [0, 1.5], b: [8, 1.5], height: 4.5, thickness: 0.2}
  - {a: [0, -1.5], b: [0, 1.5], height: 4.5, thickness: 0.2}
  - {a: [8, 1.5], b: [8, 8], height: 4.5, thickness: 0.2}
  - {a: [8, 8], b: [20, 8], height: 4.5, thickness: 0.2}
  - {a: [20, -1.5], b: [20, 8], height: 4.5, thickness: 0.2}
doors:
  - {center: [4.0, -1.5], yaw: 0.0, width: 0.9, height: 2.1}
stairs:
  # flight A rises north from the lobby floor against the north wall
  - {base: [11.0, 5.3], yaw: 1.5707963, steps: 8, rise: 0.17, run: 0.28, width: 1.2}
  # flight B rises east against the east wall: shallower, deeper treads, narrower
  - {base: [16.6, 2.5], yaw: 0.0, steps: 10, rise: 0.15, run: 0.30, width: 1.0}
robot:
  start: {x: 1.0, y: 0.0, yaw: 0.0}
  route: [[9.5, 0.0], [11.0, 2.5], [14.0, 2.5], [14.0, 0.0], [18.5, 0.0]]
  goals: [[14.0, 2.5], [18.5, 0.0]]
