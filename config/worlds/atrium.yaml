# An atrium for the RGB-D stair classifier's test set (never used for training): a wide
# flight and a short narrow one of proportions no training world has, a tall shelf of boards,
# an irregular box stack, two doors and a recess. Format: docs/worlds.md.
name: atrium
ceiling: 5.0
walls:
  - {a: [0, 0], b: [18, 0], height: 5.0, thickness: 0.2}
  - {a: [18, 0], b: [18, 12], height: 5.0, thickness: 0.2}
  - {a: [18, 12], b: [0, 12], height: 5.0, thickness: 0.2}
  - {a: [0, 12], b: [0, 0], height: 5.0, thickness: 0.2}
doors:
  - {center: [5.0, 0.0], yaw: 0.0, width: 1.0, height: 2.1}
  - {center: [18.0, 4.0], yaw: 1.5707963, width: 0.9, height: 2.1}
recesses:
  - {center: [12.0, 0.0], yaw: 0.0, width: 1.2, depth: 0.15, height: 2.2}
stairs:
  # wide, many shallow steps, rising north against the north wall
  - {base: [6.0, 7.5], yaw: 1.5707963, steps: 12, rise: 0.16, run: 0.29, width: 2.0}
  # short and narrow, steep, rising west
  - {base: [15.5, 8.5], yaw: 3.1415927, steps: 5, rise: 0.19, run: 0.26, width: 0.9}
boxes:
  # a shelf of five boards, 0.35 m apart
  - {center: [12.0, 11.5, 0.35], size: [1.6, 0.4, 0.03], yaw: 0.0}
  - {center: [12.0, 11.5, 0.70], size: [1.6, 0.4, 0.03], yaw: 0.0}
  - {center: [12.0, 11.5, 1.05], size: [1.6, 0.4, 0.03], yaw: 0.0}
  - {center: [12.0, 11.5, 1.40], size: [1.6, 0.4, 0.03], yaw: 0.0}
  - {center: [12.0, 11.5, 1.75], size: [1.6, 0.4, 0.03], yaw: 0.0}
  # an irregular stack
  - {center: [3.0, 4.0, 0.15], size: [0.5, 0.9, 0.3], yaw: 0.3}
  - {center: [3.4, 4.1, 0.35], size: [0.4, 0.9, 0.7], yaw: 0.3}
  - {center: [3.8, 4.2, 0.45], size: [0.4, 0.9, 0.9], yaw: 0.3}
  # a cabinet and a table
  - {center: [9.5, 2.0, 0.6], size: [0.6, 1.2, 1.2], yaw: 0.0}
  - {center: [14.0, 3.0, 0.73], size: [1.4, 0.8, 0.04], yaw: -0.4}
robot:
  start: {x: 2.0, y: 2.0, yaw: 0.0}
  route: [[9.0, 5.0], [13.0, 6.0]]
  goals: [[13.0, 6.0]]
