# An L-shaped office corridor: 3 m wide, east along y = 0, then north along x = 12, with rooms
# on both sides and doors of 0.8 to 1.1 m on both walls, one recess that is not a door and a
# little clutter. Format: docs/worlds.md.
name: office-l
ceiling: 2.8
walls:
  # corridor, east leg
  - {a: [0, -1.5], b: [13.5, -1.5], height: 2.8, thickness: 0.15}
  - {a: [0, 1.5], b: [10.5, 1.5], height: 2.8, thickness: 0.15}
  - {a: [0, -5.5], b: [0, 5.5], height: 2.8, thickness: 0.15}
  # corridor, north leg
  - {a: [13.5, -5.5], b: [13.5, 20], height: 2.8, thickness: 0.15}
  - {a: [10.5, 1.5], b: [10.5, 20], height: 2.8, thickness: 0.15}
  - {a: [6.5, 20], b: [17.5, 20], height: 2.8, thickness: 0.15}
  # rooms south of the east leg
  - {a: [0, -5.5], b: [17.5, -5.5], height: 2.8, thickness: 0.15}
  - {a: [5.5, -5.5], b: [5.5, -1.5], height: 2.8, thickness: 0.15}
  # rooms north of the east leg and west of the north leg
  - {a: [0, 5.5], b: [10.5, 5.5], height: 2.8, thickness: 0.15}
  - {a: [6.5, 5.5], b: [6.5, 20], height: 2.8, thickness: 0.15}
  # rooms east of the north leg
  - {a: [17.5, -5.5], b: [17.5, 20], height: 2.8, thickness: 0.15}
  - {a: [13.5, 9.0], b: [17.5, 9.0], height: 2.8, thickness: 0.15}
doors:
  - {center: [3.0, -1.5], yaw: 0.0, width: 0.9, height: 2.1}
  - {center: [8.0, -1.5], yaw: 0.0, width: 1.1, height: 2.1}
  - {center: [4.5, 1.5], yaw: 0.0, width: 0.8, height: 2.1}
  - {center: [8.5, 1.5], yaw: 0.0, width: 1.0, height: 2.1}
  - {center: [13.5, 5.0], yaw: 1.5707963, width: 0.9, height: 2.1}
  - {center: [13.5, 13.0], yaw: 1.5707963, width: 1.1, height: 2.1}
  - {center: [10.5, 3.5], yaw: 1.5707963, width: 0.8, height: 2.1}
  - {center: [10.5, 11.0], yaw: 1.5707963, width: 1.0, height: 2.1}
recesses:
  # a door-sized niche in the east wall of the north leg, opening west into the corridor
  - {center: [13.5, 7.0], yaw: 1.5707963, width: 0.9, depth: 0.2, height: 2.1}
boxes:
  - {center: [6.0, 1.05, 0.4], size: [0.6, 0.5, 0.8], yaw: 0.0}        # a cabinet on the wall
  - {center: [10.95, 16.0, 0.45], size: [0.5, 1.2, 0.9], yaw: 0.0}     # a shelf
robot:
  start: {x: 1.0, y: 0.0, yaw: 0.0}
  route: [[12, 0], [12, 16]]
  goals: [[12, 16]]
