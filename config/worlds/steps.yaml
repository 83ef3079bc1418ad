# A room with two more flights (6 x 0.20 / 0.25 m rising north, 7 x 0.14 / 0.33 m rising east),
# box stacks that look like steps (four regular tiers that end in view, five irregular
# ones), a table and a shelf of boards. Format: docs/worlds.md.
name: steps
ceiling: 3.0
walls:
  - {a: [0, 0], b: [14, 0], height: 3.0, thickness: 0.2}
  - {a: [14, 0], b: [14, 8], height: 3.0, thickness: 0.2}
  - {a: [14, 8], b: [0, 8], height: 3.0, thickness: 0.2}
  - {a: [0, 8], b: [0, 0], height: 3.0, thickness: 0.2}
doors:
  - {center: [7.0, 8.0], yaw: 0.0, width: 1.0, height: 2.1}
stairs:
  - {base: [4.0, 6.0], yaw: 1.5707963, steps: 6, rise: 0.20, run: 0.25, width: 1.0}
  - {base: [10.0, 2.0], yaw: 0.0, steps: 7, rise: 0.14, run: 0.33, width: 1.4}
boxes:
  # four regular tiers (too few steps, ends in view)
  - {center: [6.15, 4.0, 0.075], size: [0.3, 1.0, 0.15], yaw: 0.0}
  - {center: [6.45, 4.0, 0.15], size: [0.3, 1.0, 0.30], yaw: 0.0}
  - {center: [6.75, 4.0, 0.225], size: [0.3, 1.0, 0.45], yaw: 0.0}
  - {center: [7.05, 4.0, 0.30], size: [0.3, 1.0, 0.60], yaw: 0.0}
  # five tiers of irregular height
  - {center: [2.15, 2.3, 0.10], size: [0.3, 0.8, 0.2], yaw: 0.0}
  - {center: [2.45, 2.3, 0.175], size: [0.3, 0.8, 0.35], yaw: 0.0}
  - {center: [2.75, 2.3, 0.30], size: [0.3, 0.8, 0.6], yaw: 0.0}
  - {center: [3.05, 2.3, 0.35], size: [0.3, 0.8, 0.7], yaw: 0.0}
  - {center: [3.35, 2.3, 0.475], size: [0.3, 0.8, 0.95], yaw: 0.0}
  # a table and a shelf with boards every 0.3 m
  - {center: [9.0, 6.5, 0.74], size: [1.2, 0.8, 0.04], yaw: 0.2}
  - {center: [11.5, 6.8, 0.3], size: [1.0, 0.4, 0.02], yaw: 0.0}
  - {center: [11.5, 6.8, 0.6], size: [1.0, 0.4, 0.02], yaw: 0.0}
  - {center: [11.5, 6.8, 0.9], size: [1.0, 0.4, 0.02], yaw: 0.0}
  - {center: [11.5, 6.8, 1.2], size: [1.0, 0.4, 0.02], yaw: 0.0}
robot:
  start: {x: 1.0, y: 1.0, yaw: 0.0}
  route: [[8.5, 1.0], [8.5, 5.3], [2.0, 5.0], [2.0, 4.0]]
  goals: [[2.0, 4.0]]
