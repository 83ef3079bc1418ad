# An open hall, 24 x 18 m, with pillars and scattered obstacles: the navigation world.
# Format: docs/worlds.md.
name: open-hall
ceiling: 5.0
walls:
  - {a: [0, 0], b: [24, 0], height: 5.0, thickness: 0.3}
  - {a: [24, 0], b: [24, 18], height: 5.0, thickness: 0.3}
  - {a: [24, 18], b: [0, 18], height: 5.0, thickness: 0.3}
  - {a: [0, 18], b: [0, 0], height: 5.0, thickness: 0.3}
doors:
  - {center: [12.0, 0.0], yaw: 0.0, width: 1.1, height: 2.2}
  - {center: [24.0, 9.0], yaw: 1.5707963, width: 1.0, height: 2.2}
boxes:
  # pillars on a 6 m grid
  - {center: [6, 6, 2.5], size: [0.5, 0.5, 5.0], yaw: 0.0}
  - {center: [12, 6, 2.5], size: [0.5, 0.5, 5.0], yaw: 0.0}
  - {center: [18, 6, 2.5], size: [0.5, 0.5, 5.0], yaw: 0.0}
  - {center: [6, 12, 2.5], size: [0.5, 0.5, 5.0], yaw: 0.0}
  - {center: [12, 12, 2.5], size: [0.5, 0.5, 5.0], yaw: 0.0}
  - {center: [18, 12, 2.5], size: [0.5, 0.5, 5.0], yaw: 0.0}
  # clutter, kept off the driving lanes (y = 3, 9, 15 and x = 3, 21)
  - {center: [1.2, 12.0, 0.4], size: [1.0, 0.6, 0.8], yaw: 0.4}
  - {center: [9.0, 1.0, 0.35], size: [0.7, 0.7, 0.7], yaw: 0.0}
  - {center: [9.5, 12.0, 0.5], size: [2.0, 0.8, 1.0], yaw: -0.3}
  - {center: [15.0, 11.8, 0.45], size: [0.8, 1.6, 0.9], yaw: 0.2}
  - {center: [22.8, 6.0, 0.3], size: [0.6, 0.6, 0.6], yaw: 0.7}
  - {center: [21.5, 12.0, 0.6], size: [1.2, 1.2, 1.2], yaw: 0.1}
robot:
  start: {x: 2.0, y: 2.0, yaw: 0.0}
  route: [[21, 3], [21, 9], [3, 9], [3, 15], [21, 15]]
  goals: [[21, 9], [3, 15], [21, 15]]
