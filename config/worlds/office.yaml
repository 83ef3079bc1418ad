# An L-shaped office corridor (the foundation's stub world: walls only; the simulation HAL
# adds doors, recesses, stairs and clutter in the same format, see docs/worlds.md).
name: office-l
ceiling: 2.8
walls:
  - {a: [0, -1.5], b: [13.5, -1.5], height: 2.6, thickness: 0.15}
  - {a: [0, 1.5], b: [10.5, 1.5], height: 2.6, thickness: 0.15}
  - {a: [13.5, -1.5], b: [13.5, 20], height: 2.6, thickness: 0.15}
  - {a: [10.5, 1.5], b: [10.5, 20], height: 2.6, thickness: 0.15}
  - {a: [0, -1.5], b: [0, 1.5], height: 2.6, thickness: 0.15}
  - {a: [10.5, 20], b: [13.5, 20], height: 2.6, thickness: 0.15}
robot:
  start: {x: 1.0, y: 0.0, yaw: 0.0}
  route: [[12, 0], [12, 6]]
  goals: [[12, 6]]
