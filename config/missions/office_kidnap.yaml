# The office mission on the shipped prior map, with the robot carried off half-way: at 20 s
# (on the east leg, heading east) the simulated body is put down 8 m further on, in the north
# leg, facing north. Nothing but its scans can tell: the wheels and the gyro saw no motion.
# The scans still fit the east leg, worse: the drop starts a check, the whole-map search (in
# background slices) finds the north leg fitting clearly better and moves the robot there
# (were the scans to stop fitting, the robot would be lost and stand until the search found
# it), and it goes on to its goal from where it really is (docs/localization.md).
mission:
  name: office-kidnap
  robot: ../robot/p3at_sim.yaml
  parameters: ../default.yaml
  world: ../worlds/office.yaml
  map: ../maps/office.yaml
  duration: 300
  seed: 1
  speed: 0.3
  navigate: goals
  faults:
    - {kind: kidnap, at: 20.0, to: [12.0, 6.0, 1.5708]}
