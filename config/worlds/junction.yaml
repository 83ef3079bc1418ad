# A T-junction: doors next to the junction's corner and 0.6 m apart, a door into a room with
# a cabinet just inside it, a 0.5 m deep niche and a wide shallow one (not doors).
# Format: docs/worlds.md.
name: junction
ceiling: 2.8
walls:
  - {a: [0, -1.5], b: [20, -1.5], height: 2.8, thickness: 0.15}
  - {a: [0, 1.5], b: [8.5, 1.5], height: 2.8, thickness: 0.15}
  - {a: [11.5, 1.5], b: [20, 1.5], height: 2.8, thickness: 0.15}
  - {a: [0, -1.5], b: [0, 1.5], height: 2.8, thickness: 0.15}
  - {a: [20, -1.5], b: [20, 1.5], height: 2.8, thickness: 0.15}
  - {a: [8.5, 1.5], b: [8.5, 12], height: 2.8, thickness: 0.15}
  - {a: [11.5, 1.5], b: [11.5, 12], height: 2.8, thickness: 0.15}
  - {a: [8.5, 12], b: [11.5, 12], height: 2.8, thickness: 0.15}
  # a room east of the north leg
  - {a: [11.5, 3.0], b: [15.0, 3.0], height: 2.8, thickness: 0.15}
  - {a: [15.0, 3.0], b: [15.0, 7.5], height: 2.8, thickness: 0.15}
  - {a: [11.5, 7.5], b: [15.0, 7.5], height: 2.8, thickness: 0.15}
doors:
  - {center: [9.0, -1.5], yaw: 0.0, width: 0.9, height: 2.1}
  - {center: [7.9, 1.5], yaw: 0.0, width: 0.9, height: 2.1}
  - {center: [4.0, -1.5], yaw: 0.0, width: 0.9, height: 2.1}
  - {center: [5.5, -1.5], yaw: 0.0, width: 0.9, height: 2.1}
  - {center: [11.5, 5.0], yaw: 1.5707963, width: 1.0, height: 2.1}
  - {center: [8.5, 10.5], yaw: 1.5707963, width: 0.8, height: 2.1}
recesses:
  - {center: [8.5, 7.0], yaw: -1.5707963, width: 1.0, depth: 0.5, height: 2.1}
  - {center: [2.0, 1.5], yaw: 3.1415927, width: 1.2, depth: 0.25, height: 2.1}
boxes:
  - {center: [12.5, 5.0, 0.4], size: [0.5, 0.8, 0.8], yaw: 0.0}   # a cabinet just inside the room
robot:
  start: {x: 1.0, y: 0.0, yaw: 0.0}
  route: [[10, 0], [10, 10]]
  goals: [[10, 10]]
