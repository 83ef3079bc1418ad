# A cluttered basement: one 16 x 10 m room with a storeroom, boxes and pallets, recesses that
# look like doors but are not, real doors, and a stack of boxes that looks like a few steps
# (the false positive the streaming-lidar paper admitted). Format: docs/worlds.md.
name: basement
ceiling: 2.4
walls:
  - {a: [0, 0], b: [16, 0], height: 2.4, thickness: 0.25}
  - {a: [16, 0], b: [16, 10], height: 2.4, thickness: 0.25}
  - {a: [16, 10], b: [0, 10], height: 2.4, thickness: 0.25}
  - {a: [0, 10], b: [0, 0], height: 2.4, thickness: 0.25}
  - {a: [10, 6], b: [16, 6], height: 2.4, thickness: 0.15}     # storeroom
  - {a: [10, 6], b: [10, 10], height: 2.4, thickness: 0.15}
doors:
  - {center: [13.0, 6.0], yaw: 0.0, width: 0.9, height: 2.0}   # into the storeroom
  - {center: [16.0, 3.0], yaw: 1.5707963, width: 1.0, height: 2.0}   # out to the boiler room
  - {center: [4.0, 10.0], yaw: 0.0, width: 0.85, height: 2.0}
recesses:
  # niches in the south wall, opening north into the room
  - {center: [4.0, 0.0], yaw: 3.1415927, width: 0.9, depth: 0.2, height: 2.0}
  - {center: [9.0, 0.0], yaw: 3.1415927, width: 1.0, depth: 0.15, height: 2.0}
  # one in the storeroom's west wall, opening west
  - {center: [10.0, 8.0], yaw: -1.5707963, width: 0.8, depth: 0.1, height: 2.0}
boxes:
  - {center: [2.5, 7.5, 0.4], size: [0.8, 0.6, 0.8], yaw: 0.3}
  - {center: [3.5, 7.8, 0.3], size: [0.6, 0.6, 0.6], yaw: -0.2}
  - {center: [7.0, 2.2, 0.5], size: [1.2, 0.8, 1.0], yaw: 0.0}
  - {center: [8.5, 8.5, 0.15], size: [1.2, 1.0, 0.3], yaw: 0.1}      # a pallet
  - {center: [12.5, 2.6, 0.6], size: [0.5, 0.5, 1.2], yaw: 0.8}
  # the stack that looks like three steps: 0.3 m deep tiers, 0.2 m apart in height
  - {center: [5.15, 5.0, 0.1], size: [0.3, 1.0, 0.2], yaw: 0.0}
  - {center: [5.45, 5.0, 0.2], size: [0.3, 1.0, 0.4], yaw: 0.0}
  - {center: [5.75, 5.0, 0.3], size: [0.3, 1.0, 0.6], yaw: 0.0}
robot:
  start: {x: 1.0, y: 2.0, yaw: 0.0}
  route: [[4, 2.5], [11, 4.5], [14.5, 4.5], [14.5, 2.0], [12, 1.0], [8.5, 4.0], [3.5, 4.0], [1.5, 5.5]]
  goals: [[14.5, 4.5], [1.5, 5.5]]
