# A corridor at 30 degrees to the axes: walls, doors and recesses the grid sees at an angle
# (the Radon transform's case), a room behind the first door, a shallow and a 0.3 m recess.
# Format: docs/worlds.md.
name: angled
ceiling: 2.7
walls:
  - {a: [-0.75, 1.299], b: [16.57, 11.299], height: 2.6, thickness: 0.15}
  - {a: [0.75, -1.299], b: [18.07, 8.70], height: 2.6, thickness: 0.15}
  - {a: [-0.75, 1.299], b: [0.75, -1.299], height: 2.6, thickness: 0.15}
  - {a: [16.57, 11.299], b: [18.07, 8.70], height: 2.6, thickness: 0.15}
  # a room behind the first door (left side)
  - {a: [1.848, 2.799], b: [-0.152, 6.263], height: 2.6, thickness: 0.15}
  - {a: [5.312, 4.799], b: [3.312, 8.263], height: 2.6, thickness: 0.15}
  - {a: [-0.152, 6.263], b: [3.312, 8.263], height: 2.6, thickness: 0.15}
doors:
  - {center: [3.58, 3.799], yaw: 0.5236, width: 0.9, height: 2.1}
  - {center: [7.678, 2.701], yaw: 0.5236, width: 0.8, height: 2.1}
  - {center: [12.87, 5.70], yaw: 0.5236, width: 1.0, height: 2.1}
  - {center: [13.11, 9.299], yaw: 0.5236, width: 1.2, height: 2.1}
recesses:
  - {center: [8.776, 6.799], yaw: -2.618, width: 0.9, depth: 0.3, height: 2.1}
  - {center: [5.08, 1.201], yaw: 0.5236, width: 1.0, depth: 0.1, height: 2.1}
boxes:
  - {center: [10.2, 4.5, 0.45], size: [0.6, 0.5, 0.9], yaw: 0.5236}
robot:
  start: {x: 0.866, y: 0.5, yaw: 0.5236}
  route: [[16.45, 9.5]]
  goals: [[16.45, 9.5]]
